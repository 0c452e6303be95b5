#include "commands.hpp"

#include <map>

namespace rinskit::cli {
namespace {
std::map<CLI::App*, std::function<void()>>& actions() {
  static std::map<CLI::App*, std::function<void()>> a;
  return a;
}
}  // namespace

void on_run(CLI::App* sub, std::function<void()> action) { actions()[sub] = std::move(action); }

void register_all(CLI::App& app) {
  register_scheme(app);
  register_observability(app);
  register_simulate(app);
  register_navigate(app);
  register_run(app);
  register_study(app);
  register_calibrate(app);
  register_inspect(app);
  register_allan(app);
  register_trajectory(app);
}

void run_selected(CLI::App& app) {
  // Run the deepest selected subcommand that has an action.
  CLI::App* cur = &app;
  std::function<void()>* best = nullptr;
  while (true) {
    auto it = actions().find(cur);
    if (it != actions().end()) best = &it->second;
    auto subs = cur->get_subcommands();
    if (subs.empty()) break;
    cur = subs.front();
  }
  if (best) (*best)();
}

}  // namespace rinskit::cli
