#pragma once
/// @file
/// Trajectory files (TOML, docs/trajectories.md) and the built-in trajectories (data/trajectories).
#include <memory>
#include <string>
#include <vector>

#include "rinskit/traj/trajectory.hpp"

namespace rinskit::io {

/// Parse trajectory text and resolve it. `origin` names the file in error messages.
/// @throws InputError naming the file, line and field, and what was expected (also for the
///         semantic checks of traj::Trajectory: vehicle limits, poles).
std::shared_ptr<const traj::Trajectory> parse_trajectory(const std::string& text, const std::string& origin);
/// Load a built-in trajectory by name, or else a trajectory file by path.
/// @throws InputError if neither exists or the file is invalid.
std::shared_ptr<const traj::Trajectory> load_trajectory(const std::string& name_or_path);
/// Names of the built-in trajectories.
std::vector<std::string> builtin_trajectory_names();
/// The file text of a built-in trajectory (what `rinskit trajectory dump` prints), or of a file.
std::string trajectory_text(const std::string& name_or_path);

}  // namespace rinskit::io
