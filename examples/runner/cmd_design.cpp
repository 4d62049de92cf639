// `fdem design SCENE --target F [--tolerance dF]`: the smallest force of the scene's
// reinforcement for which strength reduction gives F >= target at its last stage. The stages
// before the last run as `fdem run` runs them; the last stage is excavated and its elements
// installed, and from that state (before it relaxes: each trial relaxes from it) every
// element's capacities and pretension are scaled together (fdem::smallest_reinforcement),
// each trial a strength reduction of the joints (never the elements) with the [fos] table's
// settings. Writes design.csv (every trial) and design.json ("fos": the F reached, "scale" and
// each element's capacity at it).
#include "cmd_design.hpp"

#include "fdem/stability/reinforcement_design.hpp"

namespace runner {

namespace {

struct design_request {
  double target = 1.5;
  double tolerance = 0.02;
};

template <class Space, class Law, class Damping>
int design(const fdem::io::scene_document& doc, const design_request& rq, runner_context& ctx) {
  const auto& s = doc.scene;
  fdem::design_options o;
  o.target = rq.target;
  o.tolerance = rq.tolerance;
  o.fos = read_fos_table(doc, NAN);
  auto p = prepare<Space>(s);
  if (p.sm.model.num_reinforcement() == 0)
    throw fdem::invalid_parameter("fdem design: the scene has no [[bolts]] to design");
  o.fos.relax = p.relax;
  const auto plan = fdem::excavation_plan_of(s);
  const int last = static_cast<int>(plan.size());
  progress_line line(ctx.quiet);
  line.plan(last, false);
  auto st = fdem::scene_stepper<Law, Damping>(s);
  std::vector<fdem::stage_record> history;
  if (last > 0) {
    progress_stepper<Law, Damping> ps(st, line);
    history = fdem::run_stages(p, ps, stage_reporter{ctx, line, s.name}, true, last - 1);
    if (history.back().relax.verdict != fdem::verdict::stable) {
      line.finish();
      std::cout << s.name << ": stage " << history.size() - 1 << " before the last fails already ("
                << history.back().relax.reason << "): no state to design the last stage from\n";
      return exit_no_answer;
    }
    const auto& stage = plan[static_cast<std::size_t>(last - 1)];
    fdem::excavate(p.sm, stage.region);
    if (p.sm.model.install_reinforcement(last) > 0 && p.relax.time_step > 0)
      p.sm.model.scale_density_for(p.relax.time_step, p.relax.time_step_factor);
    fdem::apply_scene_effects(p.sm.model, s, stage.depth); // the last stage's water and loads
  }
  line.finish();
  p.sm.model.begin_stage();
  const auto r = fdem::smallest_reinforcement(p.sm.model, st, p.sm.model.save(), o);
  const double wall = ctx.clock.seconds();

  const auto& m = p.sm.model;
  example::csv trials("trial,scale,force_kn,fos,stable_factor,failed_factor,fos_trials,steps");
  int k = 0;
  for (const auto& t : r.trials)
    trials.row(++k, t.scale, t.force / 1e3, t.fos.fos, t.fos.stable_factor, t.fos.failed_factor,
               t.fos.trials, t.fos.steps);
  auto j = summary_head(ctx, doc, "design");
  model_counts(j, m);
  json result = json::object();
  result.boolean("found", r.found)
      .num("target", o.target)
      .num("tolerance", o.tolerance)
      .num("fos", r.fos)
      .num("scale", r.scale)
      .integer("trials", static_cast<long long>(r.trials.size()))
      .str("reason", r.reason);
  json elements = json::array();
  for (int e = 0; e < m.num_reinforcement(); ++e) {
    const auto& el = m.reinforcement(e);
    json one = json::object();
    one.str("name", el.name)
        .num("axial_capacity_kn", el.axial_capacity * r.scale / 1e3)
        .num("shear_capacity_kn", el.shear_capacity * r.scale / 1e3)
        .num("pretension_kn", el.pretension * r.scale / 1e3);
    elements.add("", one.text());
  }
  result.sub("elements", elements);
  j.sub("result", result);
  j.sub("stages", stage_verdicts(history, s));
  j.num("wall_seconds", wall);
  const std::string csv = write_result(ctx, "design.csv", trials.text());
  const std::string js = write_result(ctx, "design.json", j.text() + "\n");
  std::ostringstream os;
  if (r.found)
    os << "F " << r.fos << " >= " << o.target << " at " << r.scale << " times the scene's forces ("
       << m.reinforcement(0).name << ": " << r.force / 1e3 << " kN): " << r.reason << "\n";
  else
    os << "no design: " << r.reason << "\n";
  os << "trials " << r.trials.size() << "\n";
  print_report(os, wall, {csv, js});
  return r.found ? exit_ok : exit_no_answer;
}

} // namespace

void add_design_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand(
      "design", "the smallest reinforcement force for which strength reduction gives F >= target");
  add_common_options(*cmd, ctx);
  static design_request rq;
  cmd->add_option("--target", rq.target, "F to reach (default 1.5)")->check(CLI::PositiveNumber);
  cmd->add_option("--tolerance", rq.tolerance, "F within this above the target (default 0.02)")
      ->check(CLI::PositiveNumber);
  on_scene(*cmd, ctx, exit_status, "design", [&ctx](const auto& doc, auto types) {
    using C = decltype(types);
    return design<typename C::space, typename C::law, typename C::damping>(doc, rq, ctx);
  });
}

} // namespace runner
