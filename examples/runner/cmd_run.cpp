// `fdem run SCENE`: the scene's excavation stages in order (depth 0 first: the unexcavated scene
// under gravity), a verdict per stage, stopping after the first failed stage unless
// --through. Writes run.csv (one row per stage) and run.json (the summary).
#include "cmd_run.hpp"

namespace runner {

namespace {

template <class Space, class Law, class Damping>
int run(const fdem::io::scene_document& doc, runner_context& ctx, bool through) {
  const auto& s = doc.scene;
  progress_line line(ctx.quiet);
  const int stages = static_cast<int>(fdem::excavation_plan_of(s).size()) + 1;
  line.plan(stages, false);
  auto p = prepare<Space>(s);
  print_option_warnings("run", s, p, ctx.quiet);
  write_water_surface(ctx, s);
  progress_stepper<Law, Damping> st(fdem::scene_stepper<Law, Damping>(s), line);
  if (!ctx.quiet)
    std::cerr << "fdem run: " << s.name << ": " << combination_text(s) << ", "
              << p.sm.model.num_blocks() << " blocks, " << p.sm.model.num_contacts()
              << " contacts, " << stages << " stages\n";
  const auto history = fdem::run_stages(p, st, stage_reporter{ctx, line, s.name}, !through);
  line.finish();
  const double wall = ctx.clock.seconds();
  bool undecided = false;
  for (const auto& r : history)
    undecided = undecided || r.relax.verdict == fdem::verdict::undecided;

  auto j = summary_head(ctx, doc, "run");
  model_counts(j, p.sm.model);
  j.boolean("through_failure", through);
  j.integer("stages_planned", stages).integer("stages_run", static_cast<long long>(history.size()));
  j.sub("start_state", start_state_json(s, history.front()));
  j.sub("stages", stage_verdicts(history, s));
  j.num("wall_seconds", wall);
  std::vector<std::string> bolt_files;
  write_reinforcement(ctx, j, bolt_files);
  const std::string csv = write_result(ctx, "run.csv", stage_csv(history, s));
  const std::string js = write_result(ctx, "run.json", j.text() + "\n");

  std::ostringstream os;
  os << start_state_text(s, history.front());
  for (const auto& r : history) {
    os << "depth " << r.depth << " m: " << fdem::to_string(r.relax.verdict) << " (" << r.relax.steps
       << " steps, " << r.relax.reason << ")\n";
    if (!r.ignored.blocks.empty()) os << "  " << ignored_text(r, s) << "\n";
    if (r.relax.verdict != fdem::verdict::stable)
      os << "  mechanism: " << mechanism_text(r.mechanism, s) << "\n";
  }
  std::vector<std::string> files{csv, js};
  files.insert(files.end(), bolt_files.begin(), bolt_files.end());
  print_report(os, wall, files);
  return undecided ? exit_no_answer : exit_ok;
}

} // namespace

void add_run_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand("run", "the scene's excavation stages, a verdict per stage");
  add_common_options(*cmd, ctx);
  static bool through = false;
  cmd->add_flag("--through", through, "go on after a failed stage (default: stop there)");
  on_scene(*cmd, ctx, exit_status, "run", [&ctx](const auto& doc, auto types) {
    using C = decltype(types);
    return run<typename C::space, typename C::law, typename C::damping>(doc, ctx, through);
  });
}

} // namespace runner
