// fdem: the scene-file runner. `fdem check|run|critical-depth|fos|design|tilt|probability SCENE
// [--out DIR] [--threads N] [--quiet] [--vtk]`; docs/SCENES.md describes scene files, the README
// what each writes. Exit codes: 0 an answer, 1 the model did not reach one, 2 bad input (nothing
// written).
#include "cmd_check.hpp"
#include "cmd_critical_depth.hpp"
#include "cmd_design.hpp"
#include "cmd_fos.hpp"
#include "cmd_probability.hpp"
#include "cmd_run.hpp"
#include "cmd_tilt.hpp"

int main(int argc, char** argv) {
  CLI::App app("fdem " + std::string(fdem::version()) +
                   ": face-to-face DEM of jointed rock slopes from scene files (docs/SCENES.md)",
               "fdem");
  app.footer("compiled solver combinations: " + runner::combinations_list() +
             "\nexit codes: 0 answer, 1 no answer reached, 2 bad input");
  app.require_subcommand(1);
  app.set_version_flag("--version", fdem::version());
  runner::runner_context ctx;
  for (int i = 0; i < argc; ++i)
    ctx.command_line += (i ? " " : "") + std::string(argv[i]);
  int status = runner::exit_ok;
  runner::add_check_command(app, ctx, status);
  runner::add_run_command(app, ctx, status);
  runner::add_critical_depth_command(app, ctx, status);
  runner::add_tilt_command(app, ctx, status);
  runner::add_fos_command(app, ctx, status);
  runner::add_design_command(app, ctx, status);
  runner::add_probability_command(app, ctx, status);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e); // --help (of the subcommand asked), --version
    std::cerr << "fdem: " << e.what() << " (try --help)\n";
    return runner::exit_bad_input;
  }
  return status;
}
