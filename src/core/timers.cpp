#include "virial/core/timers.hpp"

#include <algorithm>

namespace virial {

int PhaseTimers::declare(const std::string& phase) {
  auto it = std::find(names_.begin(), names_.end(), phase);
  if (it != names_.end()) return static_cast<int>(it - names_.begin());
  names_.push_back(phase);
  this_step_.push_back(0.0);
  return static_cast<int>(names_.size()) - 1;
}

void PhaseTimers::reset_step() { std::fill(this_step_.begin(), this_step_.end(), 0.0); }

double PhaseTimers::now() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

}  // namespace virial
