#pragma once
// The command-line options of a simulated run, shared by `rinskit simulate` and `rinskit run`:
// --config FILE, then flags that override it. Also progress on a terminal and Ctrl-C handling,
// so long runs of both commands behave alike.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <string>

#include "rinskit/io/run_config.hpp"

namespace rinskit::cli {

/// The flags as typed (empty = not given). Values with units are parsed by resolve().
struct RunFlags {
  std::string config;
  std::string scheme, errors, error_terms, duration, rate, seed, noise, init;
  std::string latitude, longitude, height, heading, pitch, roll;
  std::string dwell, turn_rate, turn_acceleration, start_after;
  std::string trajectory;
  bool heading_isolation = false;
  std::string sway_pitch, sway_roll, sway_heading;  // "AMPLITUDE,PERIOD[,PHASE]", e.g. "3deg,8s"

  /// Defaults, then the configuration file, then the flags.
  /// @throws io::InputError naming the flag ("command line: field '--duration': ...").
  io::RunConfig resolve() const;
};

/// Which run flags a command takes: all of them (simulate, run), or those of a simulated
/// record on a static base (calibrate and recalibrate: no trajectory, no sway, no configuration
/// file, no error-term selection).
enum class RunFlagSet { kAll, kStaticRecord };

/// Add the run flags to a subcommand; with_init adds --init align|truth (rinskit run).
void add_run_flags(CLI::App* sub, RunFlags* flags, bool with_init, RunFlagSet set = RunFlagSet::kAll);

/// A progress line on stderr, only if stderr is a terminal; at most every half second.
class Progress {
 public:
  Progress(std::string what, std::int64_t total);
  /// Call often; it looks at the clock only every 65536 calls' worth of `done`.
  void update(std::int64_t done) {
    if (enabled_ && done >= next_) tick(done);
  }
  void finish();

 private:
  void tick(std::int64_t done);
  std::string what_;
  std::int64_t total_, next_ = 0;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_;
};

/// Catch SIGINT and SIGTERM, so a long command can stop cleanly (its writers then remove
/// their temporary files). interrupted() says whether one arrived.
void install_interrupt_handler();
bool interrupted();
/// x quoted for a POSIX shell: in single quotes, each quote inside closed, escaped and reopened.
std::string shell_quote(const std::string& x);

/// Debian's interpreter with this executable's rinskit package first on its path (installed
/// beside it, else the build tree's, else the interpreter's own): `python_command("-m rinskit.report DIR")`.
std::string python_command(const std::string& args);

}  // namespace rinskit::cli
