// `fdem design SCENE --target F`: see cmd_design.cpp.
#pragma once

#include "runner_support.hpp"

namespace runner {

/// Adds the `design` subcommand to `app`; its callback sets `exit_status`.
void add_design_command(CLI::App& app, runner_context& ctx, int& exit_status);

} // namespace runner
