// `fdem check SCENE`: parses and validates the scene, builds its model (a block count over the
// memory is refused by the library before it allocates, with its estimate) and prints what a
// run would use: space, combination, blocks, contacts, lump points, memory, time step, and every
// option's rows (stages, search, effects) with its warnings (a stage that removes no block).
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
  os << std::setprecision(2) << std::fixed;
  row("check time") << ctx.clock.seconds() << " s\n";
  std::cout << os.str();
}

} // namespace

void add_check_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand("check", "validate a scene and print what a run would use");
  add_common_options(*cmd, ctx);
  on_scene(*cmd, ctx, exit_status, "check", [&ctx](const auto& doc, auto types) {
    report<typename decltype(types)::space>(doc, ctx);
    return exit_ok;
  });
}

} // namespace runner
