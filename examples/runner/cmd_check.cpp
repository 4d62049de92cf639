// `fdem check SCENE`: parses and validates the scene, builds its model (a block count over the
// memory is refused by the library before it allocates, with its estimate) and prints what a
// run would use: space, combination, blocks, contacts, lump points, memory, time step, and every
// option's rows (stages, search, effects) with its warnings (a stage that removes no block).
// With --relax-start it also relaxes stage 0 (the unexcavated scene, by the scene's
// initial_state) and prints each set's broken and slipping lump points. Writes nothing.
#include "cmd_check.hpp"

#include "fdem/rockmass/generate.hpp"
#include "fdem/scene/excavation_plan.hpp"

#include <iomanip>

namespace runner {

namespace {

template <class Space, class Law, class Damping>
int report(const fdem::io::scene_document& doc, const runner_context& ctx, bool relax_start) {
  const auto& s = doc.scene;
  auto p = prepare<Space>(s);
  const auto& m = p.sm.model;
  const double stable = m.stable_time_step(1.0);
  const double dt = fdem::choose_time_step(m, p.relax);
  const double bytes = m.num_blocks() * fdem::detail::bytes_per_block<Space>();
  std::ostringstream os;
  os << std::left;
  auto row = [&](const char* what) -> std::ostream& { return os << std::setw(14) << what; };
  row("scene") << s.name << " (" << ctx.scene_path
               << (doc.preset.empty() ? "" : ", preset " + doc.preset) << ")\n";
  row("space") << (Space::dim == 2 ? "plane strain" : "3D")
               << (s.dimension == fdem::dimension_choice::automatic
                       ? (Space::dim == 2 ? " (uniform along x)" : " (not uniform along x)")
                       : " (asked for)")
               << "\n";
  row("combination") << combination_text(s) << "\n";
  row("generator") << (p.sm.lattice ? "lattice (the paper's)" : "general cutter") << "\n";
  row("blocks") << m.num_blocks() << " (" << m.num_free_blocks() << " free)\n";
  row("contacts") << m.num_contacts() << "\n";
  row("lump points") << static_cast<long long>(m.num_contacts()) * Space::points << "\n";
  os << std::setprecision(3);
  row("memory") << bytes / (1024.0 * 1024.0) << " MiB (the library's estimate, "
                << static_cast<long>(fdem::detail::bytes_per_block<Space>()) << " bytes a block)\n";
  row("time step") << dt << " s (stable limit " << stable << " s"
                   << (s.solver.density_scaling ? ", density-scaled slivers" : "") << ")\n";
  // Every option's rows and warnings (fdem/io/scene_options.hpp), with what the model says.
  const auto facts = scene_facts_of(p);
  const auto options = fdem::io::describe_options(fdem::io::scene_options{}, s, &facts);
  for (const auto& [label, text] : options.rows)
    row(label.c_str()) << text << "\n";
  for (const auto& w : options.warnings)
    row("warning") << w << "\n";
  if (m.num_reinforcement() > 0) {
    // Every element installed at its stage on a copy (prepare() already refused a bad one).
    const auto links = fdem::dry_run_scene_bolts(p.sm);
    row("reinforcement") << m.num_reinforcement() << " elements, " << links.size() << " links\n";
    for (int e = 0; e < m.num_reinforcement(); ++e) {
      const auto& el = m.reinforcement(e);
      os << "  " << el.name << ": head (" << el.head.x() << ", " << el.head.y() << ") m, plunge "
         << std::atan2(-el.direction.y(), std::abs(el.direction.x())) * 180 / M_PI
         << " deg, length " << el.length << " m (bonded " << el.bonded_length << " m), stage "
         << el.install_stage << ", "
         << (el.failure == fdem::reinforcement_failure::rupture ? "ruptures" : "yields") << " at "
         << el.axial_capacity / 1e3 << " kN axial / " << el.shear_capacity / 1e3 << " kN shear\n";
      for (const auto& l : links) {
        if (l.element != e) continue;
        os << "    " << (l.kind == "tendon" ? "free length (tendon) to " : "crosses joint set ")
           << (l.joint_material >= 0 ? "'" + bolt_log().set_name(l.joint_material) + "'"
                                     : std::string(""))
           << (l.kind == "tendon" ? "" : " at ") << l.distance << " m, blocks " << l.block_i
           << " | " << l.block_j << "\n";
      }
    }
  }
  os << std::setprecision(2) << std::fixed;
  row("initial state") << fdem::to_string(s.solver.start.method);
  if (s.solver.start.method == fdem::initial_state::ramped)
    os << " (gravity over " << s.solver.start.ramp_steps << " steps)";
  os << "\n";
  int status = exit_ok;
  if (relax_start) {
    auto st = fdem::scene_stepper<Law, Damping>(s);
    const auto r0 = fdem::run_start(p.sm, st, p.relax, s.solver.start);
    row("start") << fdem::to_string(r0.relax.verdict) << " in " << r0.relax.steps << " steps, "
                 << r0.relax.wall_seconds << " s (" << r0.relax.reason << ")\n";
    os << start_state_text(s, r0);
    if (r0.relax.verdict == fdem::verdict::undecided) status = exit_no_answer;
  }
  row("check time") << ctx.clock.seconds() << " s\n";
  std::cout << os.str();
  return status;
}

} // namespace

void add_check_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand("check", "validate a scene and print what a run would use");
  add_common_options(*cmd, ctx);
  static bool relax_start = false;
  cmd->add_flag("--relax-start", relax_start,
                "also relax stage 0 (the unexcavated scene) and print each set's broken and "
                "slipping lump points");
  on_scene(*cmd, ctx, exit_status, "check", [&ctx](const auto& doc, auto types) {
    using C = decltype(types);
    return report<typename C::space, typename C::law, typename C::damping>(doc, ctx, relax_start);
  });
}

} // namespace runner
