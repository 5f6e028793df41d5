#include "virial/integrate/timeline.hpp"

#include <cmath>

namespace virial {

int Timeline::bin_for_step(double wanted, Ticks now) const {
  double ticks = wanted / tick();
  if (!(ticks >= 1)) return -1;
  int bin = ticks >= static_cast<double>(kTimeBase) ? kMaxTimeBin : static_cast<int>(std::floor(std::log2(ticks)));
  // log2 may round up just below a power of two.
  while (bin > 0 && static_cast<double>(step_ticks(bin)) > ticks) --bin;
  while (bin > 0 && (now % step_ticks(bin) != 0 || now + step_ticks(bin) > kTimeBase)) --bin;
  return bin;
}

}  // namespace virial
