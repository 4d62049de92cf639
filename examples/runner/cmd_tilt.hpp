// `fdem tilt SCENE`: see cmd_tilt.cpp.
#pragma once

#include "runner_support.hpp"

namespace runner {

/// Adds the `tilt` subcommand to `app`; its callback sets `exit_status`.
void add_tilt_command(CLI::App& app, runner_context& ctx, int& exit_status);

} // namespace runner
