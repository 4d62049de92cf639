// `fdem check SCENE`: see cmd_check.cpp.
#pragma once

#include "runner_support.hpp"

namespace runner {

/// Adds the `check` subcommand to `app`; its callback sets `exit_status`.
void add_check_command(CLI::App& app, runner_context& ctx, int& exit_status);

} // namespace runner
