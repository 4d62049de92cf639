// `fdem tilt SCENE`: a tilt-table slope (a tilt file: `name` and a `[tilt]` table,
// fdem/io/tilt_file.hpp, docs/TILT.md) tilted from rest until it fails, the mode read from what
// its blocks did, and, unless fresh_check = false, the angle confirmed by a bisection from fresh
// models. Writes tilt.csv (one row per relaxed angle), tilt_blocks.csv (each block's motion at
// failure) and tilt.json (the summary); --vtk adds every stable angle and the failure.
#include "cmd_tilt.hpp"

#include "fdem/integrate/tilt.hpp"
#include "fdem/io/tilt_file.hpp"
#include "fdem/scene/tilt_table.hpp"

namespace runner {

namespace {

constexpr double to_deg = 180.0 / 3.14159265358979323846;

/// An angle [rad] in degrees with two decimals (the march's resolution is 0.1 deg).
std::string degrees(double rad) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(2);
  os << rad * to_deg;
  return os.str();
}

int tilt(const fdem::io::tilt_document& doc, runner_context& ctx) {
  if (ctx.out.empty()) ctx.out = "results/" + doc.name;
  fdem::parallel::set_threads(ctx.threads());
  auto m = fdem::build_tilt_model(doc.slope);
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  if (!ctx.quiet)
    std::cerr << "fdem tilt: " << doc.name << ": plane strain, mohr_coulomb + local damping, "
              << m.num_blocks() - 1 << " blocks on a fixed table, " << m.num_contacts()
              << " contacts\n";
  const auto r = fdem::tilt_until_failure(
      st, m, doc.options, [&](const fdem::tilt_stage& s, const auto& model) {
        if (!ctx.quiet)
          std::cerr << "  beta " << degrees(s.beta) << " deg: " << fdem::to_string(s.relax.verdict)
                    << " (" << s.relax.steps << " steps)\n";
        if (s.relax.verdict == fdem::verdict::stable)
          write_vtk_state(ctx, doc.name, model, s.beta * to_deg, "stable");
      });
  if (r.failed)
    write_vtk_state(ctx, doc.name, m, r.failure_angle * to_deg,
                    std::string("failed: ") + fdem::to_string(r.kinematics.mode));
  double fresh = NAN;
  long fresh_steps = 0;
  if (r.failed && doc.fresh_check) {
    auto m2 = fdem::build_tilt_model(doc.slope);
    fresh = fdem::bisect_failure_angle(st, m2, r.last_stable - 0.5 * doc.options.coarse_step,
                                       r.failure_angle + 0.5 * doc.options.coarse_step, doc.options,
                                       &fresh_steps);
  }
  const double wall = ctx.clock.seconds();

  example::csv stages("order,beta_deg,verdict,steps,max_displacement_m,moving_blocks,reason");
  int k = 0;
  for (const auto& s : r.stages)
    stages.row(++k, s.beta * to_deg, fdem::to_string(s.relax.verdict), s.relax.steps,
               s.relax.max_displacement, s.relax.moving_blocks.size(), s.relax.reason);
  const auto blocks = fdem::build_tilt_blocks(doc.slope);
  example::csv motion("block,part,motion,translation_m,rotation_rad");
  for (std::size_t b = 1; b < r.kinematics.motion.size(); ++b)
    motion.row(b, blocks.part[b] == 1 ? "front" : "back", fdem::to_string(r.kinematics.motion[b]),
               r.kinematics.translation[b], r.kinematics.rotation[b]);

  json j = json::object();
  j.str("program", "fdem").str("command", "tilt").str("fdem_version", fdem::version());
  j.str("command_line", ctx.command_line).str("scene_file", ctx.scene_path);
  j.str("scene", doc.name).integer("threads", fdem::parallel::max_threads());
  model_counts(j, m);
  j.boolean("failed", r.failed).str("reason", r.reason);
  j.num("failure_angle_deg", r.failure_angle * to_deg);
  j.num("last_stable_deg", r.last_stable * to_deg);
  j.str("mode", fdem::to_string(r.kinematics.mode));
  j.num("sliding_mass_kg_per_m", r.kinematics.sliding_mass);
  j.num("rotating_mass_kg_per_m", r.kinematics.rotating_mass);
  j.num("fresh_bisection_deg", fresh * to_deg);
  j.integer("steps", r.steps).integer("fresh_steps", fresh_steps);
  j.num("wall_seconds", wall);
  const std::string a = write_result(ctx, "tilt.csv", stages.text());
  const std::string b = write_result(ctx, "tilt_blocks.csv", motion.text());
  const std::string c = write_result(ctx, "tilt.json", j.text() + "\n");

  std::ostringstream os;
  if (r.failed)
    os << doc.name << ": failed at beta " << degrees(r.failure_angle) << " deg (stable at "
       << degrees(r.last_stable) << "), " << fdem::to_string(r.kinematics.mode) << "; " << r.reason
       << "\n";
  else
    os << doc.name << ": no failure up to " << degrees(r.last_stable) << " deg (" << r.reason
       << ")\n";
  if (doc.fresh_check && r.failed) os << "fresh-model bisection: " << degrees(fresh) << " deg\n";
  print_report(os, wall, {a, b, c});
  return r.failed ? exit_ok : exit_no_answer;
}

} // namespace

void add_tilt_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand(
      "tilt", "a tilt-table slope ([tilt] table, docs/TILT.md) tilted until it fails");
  add_common_options(*cmd, ctx);
  cmd->callback([&ctx, &exit_status] {
    exit_status = guarded("tilt", [&ctx] {
      const auto doc = fdem::io::parse_tilt_file(ctx.scene_path);
      if (ctx.vtk && !vtk_available)
        throw fdem::invalid_parameter("fdem: --vtk: this fdem was built without fdem/io/vtk.hpp");
      return tilt(doc, ctx);
    });
  });
}

} // namespace runner
