// `fdem critical-depth SCENE`: the critical-depth search the paper examples run (coarse stages,
// then a march or a bisection to the scene's resolution), with its bracket. Writes
// critical_depth.csv (every stage in the order run) and critical_depth.json (the summary).
#include "cmd_critical_depth.hpp"

namespace runner {

namespace {

template <class Space, class Law, class Damping>
int search(const fdem::io::scene_document& doc, runner_context& ctx) {
  const auto& s = doc.scene;
  progress_line line(ctx.quiet);
  auto p = prepare<Space>(s);
  print_option_warnings("critical-depth", s, p, ctx.quiet);
  write_water_surface(ctx, s);
  line.plan(fdem::critical_depth_stage_estimate(p),
            s.excavation.kind != fdem::excavation_spec::polygons);
  progress_stepper<Law, Damping> st(fdem::scene_stepper<Law, Damping>(s), line);
  if (!ctx.quiet)
    std::cerr << "fdem critical-depth: " << s.name << ": " << combination_text(s) << ", "
              << p.sm.model.num_blocks() << " blocks, " << p.sm.model.num_contacts()
              << " contacts\n";
  // Every stage the search runs is a ParaView step (time = depth; a revisited depth shows its
  // last visit); the search ends restored to Ds's state, which its last visit wrote.
  const auto r = fdem::critical_depth(p, st, stage_reporter{ctx, line, s.name});
  line.finish();
  const double wall = ctx.clock.seconds();

  auto j = summary_head(ctx, doc, "critical-depth");
  model_counts(j, p.sm.model);
  json result = json::object();
  result.boolean("found", r.found)
      .num("ds_m", r.found ? r.depth : NAN)
      .num("deepest_stable_m", r.depth)
      .num("failed_m", r.found ? r.failed_depth : NAN)
      .add("bracket_m",
           "[" + json::number(r.depth) + ", " + json::number(r.found ? r.failed_depth : NAN) + "]")
      .integer("stages", r.stages)
      .integer("steps", r.steps)
      .str("reason", r.reason);
  // The failed stage that closed the bracket (its last visit) names its mechanism.
  for (auto it = r.history.rbegin(); r.found && it != r.history.rend(); ++it)
    if (it->relax.verdict != fdem::verdict::stable && it->depth == r.failed_depth) {
      result.sub("mechanism", mechanism_json(it->mechanism, s));
      break;
    }
  j.sub("result", result);
  if (!r.history.empty()) j.sub("start_state", start_state_json(s, r.history.front()));
  j.sub("stages", stage_verdicts(r.history, s));
  j.num("wall_seconds", wall);
  std::vector<std::string> bolt_files;
  write_reinforcement(ctx, j, bolt_files);
  const std::string csv = write_result(ctx, "critical_depth.csv", stage_csv(r.history, s));
  const std::string js = write_result(ctx, "critical_depth.json", j.text() + "\n");

  std::ostringstream os;
  if (r.found)
    os << "Ds " << r.depth << " m (bracket [" << r.depth << ", " << r.failed_depth
       << "] m): " << r.reason << "\n";
  else
    os << "no critical depth: " << r.reason << "\n";
  // The failed stage that closed the bracket (its last visit), and every stage's loose blocks.
  for (auto it = r.history.rbegin(); r.found && it != r.history.rend(); ++it)
    if (it->relax.verdict != fdem::verdict::stable && it->depth == r.failed_depth) {
      os << "failed at " << it->depth << " m: " << mechanism_text(it->mechanism, s) << "\n";
      break;
    }
  for (const auto& h : r.history)
    if (!h.ignored.blocks.empty())
      os << "depth " << h.depth << " m: " << ignored_text(h, s) << "\n";
  os << "stages " << r.stages << ", steps " << r.steps << "\n";
  if (!r.history.empty()) os << start_state_text(s, r.history.front());
  std::vector<std::string> files{csv, js};
  files.insert(files.end(), bolt_files.begin(), bolt_files.end());
  print_report(os, wall, files);
  return r.found ? exit_ok : exit_no_answer;
}

} // namespace

void add_critical_depth_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand("critical-depth",
                                 "the critical excavation depth Ds of a scene, with its bracket");
  add_common_options(*cmd, ctx);
  on_scene(*cmd, ctx, exit_status, "critical-depth", [&ctx](const auto& doc, auto types) {
    using C = decltype(types);
    return search<typename C::space, typename C::law, typename C::damping>(doc, ctx);
  });
}

} // namespace runner
