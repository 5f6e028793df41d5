// Wall-clock timers per phase of a step (domain, gravity, density, force, each module,
// io, ...). The phases are declared before the first step so that timings.csv has a
// fixed set of columns.
#pragma once
#include <chrono>
#include <string>
#include <vector>

namespace virial {

class PhaseTimers {
 public:
  // Returns the index of the phase, adding it if new.
  int declare(const std::string& phase);
  const std::vector<std::string>& phases() const { return names_; }
  void add(int phase, double seconds) { this_step_[phase] += seconds; }
  // Seconds spent in each phase since the last reset_step().
  const std::vector<double>& step_seconds() const { return this_step_; }
  void reset_step();

  static double now();  // monotonic wall seconds

 private:
  std::vector<std::string> names_;
  std::vector<double> this_step_;
};

// Adds the wall time of its scope to one phase.
class ScopedPhase {
 public:
  ScopedPhase(PhaseTimers& timers, int phase) : timers_(timers), phase_(phase), start_(PhaseTimers::now()) {}
  ~ScopedPhase() { timers_.add(phase_, PhaseTimers::now() - start_); }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseTimers& timers_;
  int phase_;
  double start_;
};

}  // namespace virial
