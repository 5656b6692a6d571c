// dexelmill: real-time dexel simulation of milling forces and chatter.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fmt/format.h>

#include "commands.hpp"
#include "dexelmill/model.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dexelmill: dexel-based milling force and chatter simulation (SI units)"};
  app.require_subcommand(1);
  int exit_code = 0;
  dexelmill::cli::add_run(app, exit_code);
  dexelmill::cli::add_validate(app, exit_code);
  dexelmill::cli::add_lobes(app, exit_code);
  dexelmill::cli::add_bench(app, exit_code);
  dexelmill::cli::add_rt(app, exit_code);
  dexelmill::cli::add_replay(app, exit_code);
  dexelmill::cli::add_hil(app, exit_code);
  dexelmill::cli::add_keys(app, exit_code);
  dexelmill::cli::add_outputs(app, exit_code);
  dexelmill::cli::add_study(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const dexelmill::ConfigError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
  return exit_code;
}
