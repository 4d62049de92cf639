// `fdem run SCENE`: the scene's excavation stages in order (depth 0 first: the unexcavated scene
// under gravity), a verdict per stage, stopping after the first failed stage unless
// --through. Writes run.csv (one row per stage) and run.json (the summary).
#include "cmd_run.hpp"

#include "fdem/excavation/scene_plan.hpp"

namespace runner {

namespace {

template <class Space, class Law, class Damping>
int run(const fdem::io::scene_document& doc, runner_context& ctx, bool through) {
  const auto& s = doc.scene;
  progress_line line(ctx.quiet);
  stage_status status;
  const auto plan = fdem::excavation_plan_of(s);
  status.stages_planned = static_cast<int>(plan.size()) + 1;
  status.depth = 0;
  auto p = prepare<Space>(s);
  progress_stepper<Law, Damping> st(fdem::scene_stepper<Law, Damping>(s), line, status);
  if (!ctx.quiet)
    std::cerr << "fdem run: " << s.name << ": " << combination_text(s) << ", "
              << p.sm.model.num_blocks() << " blocks, " << p.sm.model.num_contacts()
              << " contacts, " << status.stages_planned << " stages\n";
  std::size_t done = 0;
  const auto history = fdem::run_stages(
      p, st,
      [&](const fdem::stage_record& rec, const auto& model) {
        write_vtk_state(ctx, s.name, model, rec.depth, fdem::to_string(rec.relax.verdict));
        status.depth = done < plan.size() ? plan[done].depth : NAN;
        ++done;
      },
      !through);
  line.finish();
  const double wall = ctx.clock.seconds();
  bool undecided = false;
  for (const auto& r : history)
    undecided = undecided || r.relax.verdict == fdem::verdict::undecided;

  auto j = summary_head(ctx, doc, "run");
  model_counts(j, p.sm.model);
  j.boolean("through_failure", through);
  j.integer("stages_planned", status.stages_planned)
      .integer("stages_run", static_cast<long long>(history.size()));
  j.sub("stages", stage_verdicts(history));
  j.num("wall_seconds", wall);
  const std::string csv = write_result(ctx, "run.csv", stage_csv(history));
  const std::string js = write_result(ctx, "run.json", j.text() + "\n");

  std::ostringstream os;
  for (const auto& r : history)
    os << "depth " << r.depth << " m: " << fdem::to_string(r.relax.verdict) << " (" << r.relax.steps
       << " steps, " << r.relax.reason << ")\n";
  os << "wall " << wall << " s\nresults " << csv << ", " << js << "\n";
  std::cout << os.str();
  return undecided ? exit_no_answer : exit_ok;
}

} // namespace

void add_run_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand("run", "the scene's excavation stages, a verdict per stage");
  add_common_options(*cmd, ctx);
  static bool through = false;
  cmd->add_flag("--through", through, "go on after a failed stage (default: stop there)");
  cmd->callback([&ctx, &exit_status] {
    exit_status = guarded("run", [&ctx] {
      const auto doc = load_scene(ctx);
      return dispatch(doc.scene, [&](auto space, auto law, auto damping) {
        return run<typename decltype(space)::type, typename decltype(law)::type,
                   typename decltype(damping)::type>(doc, ctx, through);
      });
    });
  });
}

} // namespace runner
