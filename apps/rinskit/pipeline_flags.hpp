#pragma once
// The command line over the library's pipelines: the library's option errors renamed to the
// flags a user typed, and a pipeline epoch as a row of the navigation CSV.
#include <map>
#include <string>
#include <utility>

#include "rinskit/io/errors.hpp"
#include "rinskit/io/nav_output.hpp"
#include "rinskit/math/so3.hpp"
#include "rinskit/pipeline/navigation_errors.hpp"

namespace rinskit::cli {

/// Option name in the library → flag.
using FlagNames = std::map<std::string, std::string>;

/// Run f; an io::InputError about a library option ("... options") is rethrown naming its flag.
template <typename F>
auto with_option_flags(const FlagNames& names, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const io::InputError& e) {
    const std::string& file = e.file();
    const auto it = names.find(e.field());
    if (file.size() < 8 || file.compare(file.size() - 8, 8, " options") != 0 || it == names.end()) throw;
    const std::string what = e.what();
    const std::string tag = "field '" + e.field() + "': ";
    const auto at = what.find(tag);
    throw io::InputError("command line", 0, it->second, at == std::string::npos ? what : what.substr(at + tag.size()));
  }
}

/// One row of the navigation CSV.
inline io::NavRecord nav_record(const pipeline::NavEpoch& e) {
  io::NavRecord r;
  r.t = e.t;
  r.pos = e.state.pos;
  r.v_n = e.state.v_n;
  r.att_b = m2a(e.C_n_b());
  r.has_error = e.has_error;
  r.dpos_enu = e.dpos_enu;
  r.dv_n = e.dv_n;
  r.att_error = e.phi.norm();
  if (e.sigma) {
    r.has_sigma = true;
    r.sigma_phi = e.sigma->segment<3>(0);
    r.sigma_v_n = e.sigma->segment<3>(3);
    r.sigma_pos_enu = e.sigma->segment<3>(6);
  }
  return r;
}

}  // namespace rinskit::cli
