#pragma once

#include <CLI/CLI.hpp>

namespace dexelmill::cli {

// Each adds its subcommand to the app; the callback runs it and sets the exit code.
void add_run(CLI::App& app, int& exit_code);
void add_validate(CLI::App& app, int& exit_code);
void add_lobes(CLI::App& app, int& exit_code);
void add_bench(CLI::App& app, int& exit_code);
void add_rt(CLI::App& app, int& exit_code);
void add_replay(CLI::App& app, int& exit_code);
void add_hil(CLI::App& app, int& exit_code);
void add_keys(CLI::App& app, int& exit_code);
void add_outputs(CLI::App& app, int& exit_code);
void add_study(CLI::App& app, int& exit_code);

}  // namespace dexelmill::cli
