#pragma once
// Registration of the CLI subcommands. Each command file defines register_<name>(), which adds
// its CLI11 subcommand and a callback; main() parses, then runs the selected callback.
#include <CLI/CLI.hpp>
#include <functional>

namespace rinskit::cli {

/// Thrown by a command to exit with a code after it has printed its own message.
struct ExitCode {
  int code;
};

/// Register a command's action, to run after parsing when that subcommand is selected.
void on_run(CLI::App* sub, std::function<void()> action);

void register_all(CLI::App& app);
void run_selected(CLI::App& app);

// One per command file (cmd_<name>.cpp).
void register_scheme(CLI::App& app);         // cmd_scheme.cpp
void register_scheme_search(CLI::App* scheme);  // cmd_scheme_search.cpp: scheme search
void register_observability(CLI::App& app);  // cmd_observability.cpp
void register_simulate(CLI::App& app);       // cmd_simulate.cpp
void register_navigate(CLI::App& app);       // cmd_navigate.cpp: navigate, align
void register_run(CLI::App& app);            // cmd_run.cpp
void register_study(CLI::App& app);          // cmd_study.cpp: study, paper (the main job), job
void register_calibrate(CLI::App& app);      // cmd_calibrate.cpp: calibrate, compensate
void register_inspect(CLI::App& app);        // cmd_inspect.cpp
void register_allan(CLI::App& app);          // cmd_allan.cpp
void register_trajectory(CLI::App& app);     // cmd_trajectory.cpp: trajectory list, show, dump

}  // namespace rinskit::cli
