// The integer timeline: [TimeBegin, TimeMax] is cut into 2^60 ticks; a particle's step
// is 2^bin ticks and begins at a multiple of its length, so steps nest and all particles
// meet at the sync points of the largest steps (GADGET's power-of-two timestep bins).
#pragma once
#include <cstdint>

namespace virial {

using Ticks = std::int64_t;
inline constexpr int kMaxTimeBin = 60;
inline constexpr Ticks kTimeBase = Ticks{1} << kMaxTimeBin;

class Timeline {
 public:
  Timeline(double time_begin, double time_max) : begin_(time_begin), end_(time_max) {}

  double begin() const { return begin_; }
  double end() const { return end_; }
  double tick() const { return (end_ - begin_) / static_cast<double>(kTimeBase); }
  double time(Ticks ti) const { return begin_ + static_cast<double>(ti) * tick(); }
  static Ticks step_ticks(int bin) { return Ticks{1} << bin; }
  double step_time(int bin) const { return static_cast<double>(step_ticks(bin)) * tick(); }

  // The largest bin whose step does not exceed `wanted` (internal time), that starts at
  // `now` (now must be a multiple of the step) and ends no later than kTimeBase.
  // Returns -1 when `wanted` is shorter than one tick.
  int bin_for_step(double wanted, Ticks now) const;

  // Factors of the drift (x += v * factor) and kick (v += a * factor) between two
  // times; here plain time differences, comoving integration changes these only.
  double drift_factor(double t0, double t1) const { return t1 - t0; }
  double kick_factor(double t0, double t1) const { return t1 - t0; }

 private:
  double begin_, end_;
};

}  // namespace virial
