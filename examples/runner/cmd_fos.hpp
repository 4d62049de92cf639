// `fdem fos SCENE`: see cmd_fos.cpp.
#pragma once

#include "runner_support.hpp"

namespace runner {

/// Adds the `fos` subcommand to `app`; its callback sets `exit_status`.
void add_fos_command(CLI::App& app, runner_context& ctx, int& exit_status);

} // namespace runner
