// `fdem run SCENE`: see cmd_run.cpp.
#pragma once

#include "runner_support.hpp"

namespace runner {

/// Adds the `run` subcommand to `app`; its callback sets `exit_status`.
void add_run_command(CLI::App& app, runner_context& ctx, int& exit_status);

} // namespace runner
