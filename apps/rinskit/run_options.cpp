#include "run_options.hpp"

#include <cstdlib>

#include <filesystem>

#include <fmt/format.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>

#include "flags.hpp"
#include "rinskit/io/error_model_file.hpp"
#include "rinskit/io/errors.hpp"
#include "rinskit/io/quantity.hpp"
#include "rinskit/math/units.hpp"

namespace rinskit::cli {
namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

imu::Sway sway(const std::string& flag, const std::string& text) {
  std::vector<std::string> parts;
  std::size_t b = 0;
  for (;;) {
    const std::size_t c = text.find(',', b);
    parts.push_back(text.substr(b, c == std::string::npos ? std::string::npos : c - b));
    if (c == std::string::npos) break;
    b = c + 1;
  }
  if (parts.size() < 2 || parts.size() > 3)
    throw io::InputError("command line", 0, flag,
                         "expected AMPLITUDE,PERIOD[,PHASE], e.g. \"3deg,8s\" or \"3deg,8s,90deg\"");
  imu::Sway s;
  s.amplitude = flag_quantity(flag, parts[0], io::Dimension::kAngle);
  s.period = flag_quantity(flag, parts[1], io::Dimension::kTime);
  if (parts.size() == 3) s.phase = flag_quantity(flag, parts[2], io::Dimension::kAngle);
  if (!(s.period > 0)) throw io::InputError("command line", 0, flag, "the period must be positive");
  return s;
}

}  // namespace

void add_run_flags(CLI::App* sub, RunFlags* f, bool with_init, RunFlagSet set) {
  const bool all = set == RunFlagSet::kAll;
  if (all) sub->add_option("--config", f->config, "run configuration file (TOML; docs/simulation.md)");
  sub->add_option("--scheme", f->scheme, "rotation scheme: built-in name or file (default fan48)");
  sub->add_option("--errors", f->errors, "IMU error model: built-in name or file (default fan2021-table6)");
  if (all)
    sub->add_option("--error-terms", f->error_terms,
                    "only these error terms act, comma-separated, e.g. gyro.bias,accel.bias (default all)");
  sub->add_option("--duration", f->duration, "length with a unit, e.g. 6h, 3d (default 1h)");
  sub->add_option("--rate", f->rate, "sampling rate in Hz (default 100)");
  sub->add_option("--seed", f->seed, "seed of every random draw (default 1)");
  sub->add_option("--noise", f->noise, "on|off: the error model's random terms (default on)");
  sub->add_option("--latitude", f->latitude, "degrees, or with a unit (default 34 deg)");
  sub->add_option("--longitude", f->longitude, "degrees, or with a unit (default 0 deg)");
  sub->add_option("--height", f->height, "with a unit, e.g. 50m (default 0 m)");
  sub->add_option("--heading", f->heading, "body heading, clockwise from North: degrees, or with a unit (default 0 deg)");
  sub->add_option("--pitch", f->pitch, "body pitch: degrees, or with a unit (default 0 deg)");
  sub->add_option("--roll", f->roll, "body roll: degrees, or with a unit (default 0 deg)");
  sub->add_option("--dwell", f->dwell, "dwell after every rotation, e.g. 10s (overrides the scheme)");
  sub->add_option("--start-after", f->start_after,
                  "rest this long before the scheme's first step, e.g. 5min: a static start to align or calibrate on");
  sub->add_option("--turn-rate", f->turn_rate, "rotation rate, e.g. 10deg/s (overrides the scheme)");
  sub->add_option("--turn-acceleration", f->turn_acceleration, "e.g. 10deg/s^2 (overrides the scheme)");
  if (!all) {
    if (with_init) sub->add_option("--init", f->init, "align|truth (default align)");
    return;
  }
  sub->add_option("--trajectory", f->trajectory,
                  "a moving base: built-in trajectory (harbour, ocean-3d, land) or file (docs/trajectories.md)");
  sub->add_flag("--heading-isolation", f->heading_isolation,
                "the outer gimbal also turns against the vehicle's yaw (outer axis vertical; with --trajectory)");
  sub->add_option("--sway-pitch", f->sway_pitch, "pitch oscillation AMPLITUDE,PERIOD[,PHASE], e.g. 3deg,8s");
  sub->add_option("--sway-roll", f->sway_roll, "roll oscillation AMPLITUDE,PERIOD[,PHASE]");
  sub->add_option("--sway-heading", f->sway_heading, "heading oscillation AMPLITUDE,PERIOD[,PHASE]");
  if (with_init) sub->add_option("--init", f->init, "align|truth: align first (the turntable keeps turning), or start from the true attitude (default align)");
}

io::RunConfig RunFlags::resolve() const {
  io::RunConfig c;
  if (!config.empty()) io::load_run_config(config, &c);
  using io::Dimension;
  if (!scheme.empty()) c.scheme = scheme;
  if (!trajectory.empty()) c.trajectory = trajectory;
  if (heading_isolation) c.heading_isolation = true;
  if (!errors.empty()) c.errors = errors;
  if (!error_terms.empty()) {
    c.error_terms.clear();
    std::size_t b = 0;
    for (;;) {
      const std::size_t e = error_terms.find(',', b);
      const std::string t = error_terms.substr(b, e == std::string::npos ? std::string::npos : e - b);
      try {
        io::parse_error_term(t);
      } catch (const io::InputError& err) {
        throw io::InputError("command line", 0, "--error-terms", err.what());
      }
      c.error_terms.push_back(t);
      if (e == std::string::npos) break;
      b = e + 1;
    }
  }
  if (!duration.empty()) c.duration = flag_quantity("--duration", duration, Dimension::kTime);
  if (!rate.empty()) {
    // A bare number is Hz here (the flag says so); a unit is accepted too.
    double v = 0;
    const bool bare = rate.find_first_not_of("0123456789.eE+-") == std::string::npos;
    v = bare ? flag_quantity("--rate", rate + " Hz", Dimension::kFrequency)
             : flag_quantity("--rate", rate, Dimension::kFrequency);
    c.rate = v;
  }
  if (!seed.empty()) {
    try {
      std::size_t pos = 0;
      const unsigned long long v = std::stoull(seed, &pos);
      if (pos != seed.size() || seed[0] == '-') throw std::invalid_argument("");
      c.seed = v;
    } catch (const std::exception&) {
      throw io::InputError("command line", 0, "--seed", fmt::format("expected a whole number >= 0, got '{}'", seed));
    }
  }
  if (!noise.empty()) {
    if (noise == "on")
      c.noise = true;
    else if (noise == "off")
      c.noise = false;
    else
      throw io::InputError("command line", 0, "--noise", fmt::format("expected on or off, got '{}'", noise));
  }
  if (!init.empty()) {
    if (init != "align" && init != "truth")
      throw io::InputError("command line", 0, "--init", fmt::format("expected align or truth, got '{}'", init));
    c.init = init;
  }
  if (!latitude.empty()) {
    c.base.position.lat = flag_degrees("--latitude", latitude);
    if (std::abs(c.base.position.lat) > 90 * units::deg)
      throw io::InputError("command line", 0, "--latitude", "must be within -90..90 deg");
  }
  if (!longitude.empty()) c.base.position.lon = flag_degrees("--longitude", longitude);
  if (!height.empty()) c.base.position.h = flag_quantity("--height", height, Dimension::kLength);
  if (!heading.empty()) c.base.heading = flag_degrees("--heading", heading);
  if (!pitch.empty()) c.base.pitch = flag_degrees("--pitch", pitch);
  if (!roll.empty()) c.base.roll = flag_degrees("--roll", roll);
  if (!dwell.empty()) c.timing.dwell = flag_quantity("--dwell", dwell, Dimension::kTime);
  if (!start_after.empty()) c.timing.start_after = flag_quantity("--start-after", start_after, Dimension::kTime);
  if (!turn_rate.empty()) c.timing.rate = flag_quantity("--turn-rate", turn_rate, Dimension::kAngularRate);
  if (!turn_acceleration.empty())
    c.timing.acceleration = flag_quantity("--turn-acceleration", turn_acceleration, Dimension::kAngularAcceleration);
  if (!sway_pitch.empty()) c.base.sway_pitch = sway("--sway-pitch", sway_pitch);
  if (!sway_roll.empty()) c.base.sway_roll = sway("--sway-roll", sway_roll);
  if (!sway_heading.empty()) c.base.sway_heading = sway("--sway-heading", sway_heading);
  if (!(c.duration > 0)) throw io::InputError("command line", 0, "--duration", "must be positive");
  if (!(c.rate > 0)) throw io::InputError("command line", 0, "--rate", "must be positive");
  return c;
}

Progress::Progress(std::string what, std::int64_t total)
    : what_(std::move(what)), total_(total), enabled_(::isatty(2) == 1) {
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::tick(std::int64_t done) {
  next_ = done + 65536;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(500)) return;
  last_ = now;
  const double el = std::chrono::duration<double>(now - start_).count();
  const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 0.0;
  const double eta = frac > 0 ? el * (1 - frac) / frac : 0.0;
  std::fprintf(stderr, "\r%s: %5.1f%%  %.1f M samples/s  %.0f s left   ", what_.c_str(), 100 * frac,
               el > 0 ? static_cast<double>(done) / el / 1e6 : 0.0, eta);
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_ && std::chrono::steady_clock::now() - start_ >= std::chrono::milliseconds(500)) {
    std::fprintf(stderr, "\r%*s\r", 79, "");
    std::fflush(stderr);
  }
}

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool interrupted() { return g_interrupted != 0; }

std::string shell_quote(const std::string& x) {
  std::string o = "'";
  for (char c : x) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

#ifndef RINSKIT_PYTHON
#define RINSKIT_PYTHON "/usr/bin/python3"
#endif
#ifndef RINSKIT_PYTHON_DIR
#define RINSKIT_PYTHON_DIR ""
#endif
#ifndef RINSKIT_PYTHON_INSTALL_DIR
#define RINSKIT_PYTHON_INSTALL_DIR ""
#endif

namespace {
// Where the rinskit Python package is for this executable: installed beside it
// (<prefix>/bin/rinskit and <prefix>/RINSKIT_PYTHON_INSTALL_DIR/rinskit), else the build tree's
// (the executable in the build folder), else "" (the interpreter's own, e.g. from pip).
std::string python_dir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const std::string installed = RINSKIT_PYTHON_INSTALL_DIR;
  if (!ec && !installed.empty()) {
    const fs::path dir = exe.parent_path().parent_path() / installed;
    if (fs::exists(dir / "rinskit" / "__init__.py", ec)) return dir.string();
  }
  const std::string build = RINSKIT_PYTHON_DIR;
  if (!build.empty() && fs::exists(fs::path(build) / "rinskit" / "__init__.py", ec)) return build;
  return "";
}
}  // namespace

std::string python_command(const std::string& args) {
  std::string path = python_dir();
  if (const char* extra = std::getenv("PYTHONPATH"); extra && *extra) path += (path.empty() ? "" : ":") + std::string(extra);
  return fmt::format("PYTHONPATH={} {} {}", shell_quote(path), RINSKIT_PYTHON, args);
}

}  // namespace rinskit::cli
