// `fdem critical-depth SCENE`: see cmd_critical_depth.cpp.
#pragma once

#include "runner_support.hpp"

namespace runner {

/// Adds the `critical-depth` subcommand to `app`; its callback sets `exit_status`.
void add_critical_depth_command(CLI::App& app, runner_context& ctx, int& exit_status);

} // namespace runner
