// `fdem fos SCENE [--stage K | --depth D] [--tolerance T]`: the scene's excavation stages run
// to stage K (stage 0 = the unexcavated slope; default: the plan's last stage), then the factor
// of safety F (fdem::factor_of_safety: c, tan(phi) and optionally sigma_t divided by F until the
// state fails) from that equilibrium. When a stage on the way fails, F is taken at the deepest
// stable stage instead (rebuilt from the start). An optional [fos] table sets the search;
// options given on the command line override it. Writes fos.csv (one row per trial),
// fos_stages.csv (the stages run, each set's broken and slipping points) and fos.json (the
// summary, with the start state and the mechanism of the failed trial at the bracket's top).
#include "cmd_fos.hpp"

#include "fdem/stability/factor_of_safety.hpp"

namespace runner {

namespace {

struct fos_request {
  int stage = -1;     ///< -1 = not asked
  double depth = NAN; ///< NaN = not asked
  double tolerance = NAN;
};

/// The plan's stage index that `rq` asks for (0 = unexcavated).
int target_stage(const fdem::scene& s, const fos_request& rq) {
  const auto plan = fdem::excavation_plan_of(s);
  const int last = static_cast<int>(plan.size());
  if (rq.stage >= 0) {
    if (rq.stage > last)
      throw fdem::invalid_parameter("fdem fos: --stage " + std::to_string(rq.stage) +
                                    " is beyond the plan: stages 0.." + std::to_string(last));
    return rq.stage;
  }
  if (std::isfinite(rq.depth)) {
    int k = 0; // the deepest stage not deeper than D
    for (int i = 0; i < last; ++i)
      if (plan[static_cast<std::size_t>(i)].depth <= rq.depth + 1e-9) k = i + 1;
    return k;
  }
  return last;
}

template <class Space, class Law, class Damping>
int fos(const fdem::io::scene_document& doc, const fos_request& rq, runner_context& ctx) {
  const auto& s = doc.scene;
  const fdem::fos_options base_opt = read_fos_table(doc, rq.tolerance);
  const int target = target_stage(s, rq);
  const auto plan = fdem::excavation_plan_of(s);
  progress_line line(ctx.quiet);
  line.plan(target + 1, false);
  // Stages 0..upto on a fresh model, stopping at the first failure.
  auto run_to = [&](fdem::prepared_scene<Space>& p, int upto) {
    progress_stepper<Law, Damping> st(fdem::scene_stepper<Law, Damping>(s), line);
    return fdem::run_stages(p, st, stage_reporter{ctx, line, s.name}, true, upto);
  };
  auto p = prepare<Space>(s);
  print_option_warnings("fos", s, p, ctx.quiet);
  write_water_surface(ctx, s);
  if (!ctx.quiet)
    std::cerr << "fdem fos: " << s.name << ": " << combination_text(s) << ", "
              << p.sm.model.num_blocks() << " blocks, " << p.sm.model.num_contacts()
              << " contacts, stages 0.." << target << "\n";
  auto history = run_to(p, target);
  int used = static_cast<int>(history.size()) - 1;
  const bool target_failed = history.back().relax.verdict != fdem::verdict::stable;
  if (target_failed) {
    if (used == 0) {
      line.finish();
      std::cout << s.name << ": the unexcavated slope does not stand ("
                << history.back().relax.reason << "): no equilibrium to reduce\n";
      return exit_no_answer;
    }
    --used;
    p = prepare<Space>(s);
    line.plan(static_cast<int>(history.size()) + used + 1, false); // the rerun counts on
    run_to(p, used);
  }
  line.finish();
  const double depth = used == 0 ? 0.0 : plan[static_cast<std::size_t>(used - 1)].depth;
  if (!ctx.quiet)
    std::cerr << "  strength reduction at stage " << used << " (depth " << depth << " m)\n";
  fdem::fos_options o = base_opt;
  o.relax = p.relax;
  const auto r = fdem::factor_of_safety(p.sm.model, fdem::scene_stepper<Law, Damping>(s), o);
  const double wall = ctx.clock.seconds();

  example::csv trials("round,factor,verdict,steps,max_displacement_m,wall_seconds,reason");
  for (const auto& t : r.history)
    trials.row(t.round, t.factor, fdem::to_string(t.verdict), t.steps, t.max_displacement,
               t.wall_seconds, t.reason);
  auto j = summary_head(ctx, doc, "fos");
  model_counts(j, p.sm.model);
  json at = json::object();
  at.integer("stage", used).num("depth_m", depth).integer("target_stage", target);
  at.boolean("target_failed", target_failed);
  j.sub("state", at);
  std::string blocks, points;
  for (const int b : r.failure.moving_blocks)
    blocks += (blocks.empty() ? "" : ", ") + std::to_string(b);
  for (const auto& q : r.failure.slipping_points)
    points += std::string(points.empty() ? "" : ", ") + "[" + std::to_string(q.contact) + ", " +
              std::to_string(q.point) + "]";
  json result = json::object();
  result.boolean("found", r.found)
      .num("fos", r.fos)
      .add("bracket",
           "[" + json::number(r.stable_factor) + ", " + json::number(r.failed_factor) + "]")
      .num("tolerance", o.tolerance)
      .boolean("reduce_tensile", o.reduce_tensile)
      .integer("trials", r.trials)
      .integer("rounds", r.rounds)
      .integer("steps", r.steps)
      .str("reason", r.reason);
  j.sub("result", result);
  std::string trials_json;
  for (const auto& t : r.history) {
    json one = json::object();
    one.integer("round", t.round)
        .num("factor", t.factor)
        .str("verdict", fdem::to_string(t.verdict));
    trials_json += (trials_json.empty() ? "" : ", ") + one.text();
  }
  j.add("trials", "[" + trials_json + "]");
  json mech = json::object();
  mech.add("moving_blocks", "[" + blocks + "]").add("slip_points", "[" + points + "]");
  j.sub("mechanism", mech);
  j.sub("start_state", start_state_json(s, history.front()));
  j.sub("stages", stage_verdicts(history, s));
  j.num("wall_seconds", wall);
  std::vector<std::string> bolt_files;
  write_reinforcement(ctx, j, bolt_files); // the stages up to the analysed equilibrium
  const std::string csv = write_result(ctx, "fos.csv", trials.text());
  const std::string stages_csv = write_result(ctx, "fos_stages.csv", stage_csv(history, s));
  const std::string js = write_result(ctx, "fos.json", j.text() + "\n");

  std::ostringstream os;
  if (target_failed)
    os << "stage " << used + 1 << " failed: F from the deepest stable stage " << used << "\n";
  if (r.found)
    os << "F " << r.fos << " (bracket [" << r.stable_factor << ", " << r.failed_factor
       << "]) at depth " << depth << " m: " << r.reason << "\n";
  else
    os << "no factor of safety: " << r.reason << "\n";
  os << "trials " << r.trials << ", moving blocks " << r.failure.moving_blocks.size() << "\n";
  os << start_state_text(s, history.front());
  std::vector<std::string> files{csv, stages_csv, js};
  files.insert(files.end(), bolt_files.begin(), bolt_files.end());
  print_report(os, wall, files);
  return r.found ? exit_ok : exit_no_answer;
}

} // namespace

void add_fos_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand(
      "fos", "the factor of safety (strength reduction) of a scene after its excavation stages");
  add_common_options(*cmd, ctx);
  static fos_request rq;
  auto* stage = cmd->add_option("--stage", rq.stage,
                                "stage to reduce at (0 = unexcavated; "
                                "default: the plan's last)")
                    ->check(CLI::NonNegativeNumber);
  cmd->add_option("--depth", rq.depth, "m: the deepest stage not deeper than this")
      ->check(CLI::NonNegativeNumber)
      ->excludes(stage);
  cmd->add_option("--tolerance", rq.tolerance, "width of the F bracket (overrides [fos])")
      ->check(CLI::PositiveNumber);
  on_scene(*cmd, ctx, exit_status, "fos", [&ctx](const auto& doc, auto types) {
    using C = decltype(types);
    return fos<typename C::space, typename C::law, typename C::damping>(doc, rq, ctx);
  });
}

} // namespace runner
