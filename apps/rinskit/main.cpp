// rinskit: the command-line tool. Each subcommand lives in its own file and registers here.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <fmt/format.h>
#include <string>

#include "commands.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"rinskit: design, analyse, simulate and navigate dual-axis rotating INS"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rinskit ") + rinskit::kVersion);
  rinskit::cli::register_all(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; real usage errors get one line.
    if (e.get_exit_code() == 0) return app.exit(e);
    fmt::print(stderr, "rinskit: error: {} (see rinskit --help)\n", e.what());
    return 1;
  }
  try {
    rinskit::cli::run_selected(app);
  } catch (const rinskit::cli::ExitCode& e) {
    return e.code;
  } catch (const std::exception& e) {
    fmt::print(stderr, "rinskit: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
