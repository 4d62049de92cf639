// `fdem check SCENE`: parses and validates the scene, builds its model (a block count over the
// memory is refused by the library before it allocates, with its estimate) and prints what a
// run would use: space, combination, blocks, contacts, lump points, memory, time step, stages.
// Writes nothing.
#include "cmd_check.hpp"

#include "fdem/excavation/scene_plan.hpp"
#include "fdem/rockmass/generate.hpp"

#include <iomanip>

namespace runner {

namespace {

template <class Space> void report(const fdem::io::scene_document& doc, const runner_context& ctx) {
  const auto& s = doc.scene;
  auto p = prepare<Space>(s);
  const auto& m = p.sm.model;
  const double stable = m.stable_time_step(1.0);
  const double dt = fdem::choose_time_step(m, p.relax);
  const double bytes = m.num_blocks() * fdem::detail::bytes_per_block<Space>();
  const auto plan = fdem::excavation_plan_of(s);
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
  row("stages") << plan.size() + 1 << " (depth 0 and " << plan.size() << " excavation stages)\n";
  row("search") << "step " << s.search.step << " m, resolution " << s.search.resolution << " m, "
                << (s.search.march ? "march back " + std::to_string(s.search.march_back) : "bisect")
                << "\n";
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
  row("check time") << ctx.clock.seconds() << " s\n";
  std::cout << os.str();
}

} // namespace

void add_check_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand("check", "validate a scene and print what a run would use");
  add_common_options(*cmd, ctx);
  on_scene(*cmd, ctx, exit_status, "check", [&ctx](const auto& doc, auto space, auto, auto) {
    report<typename decltype(space)::type>(doc, ctx);
    return exit_ok;
  });
}

} // namespace runner
