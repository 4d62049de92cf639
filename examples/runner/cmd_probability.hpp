// `fdem probability SCENE`: see cmd_probability.cpp.
#pragma once

#include "runner_support.hpp"

namespace runner {

/// Adds the `probability` subcommand to `app`; its callback sets `exit_status`.
void add_probability_command(CLI::App& app, runner_context& ctx, int& exit_status);

} // namespace runner
