// The simulation volume: a periodic box of size Lx x Ly x Lz (a cube or an elongated
// box), or open boundaries; in 1-D and 2-D runs the unused coordinates are 0.
#pragma once
#include <cmath>

#include "virial/core/vec3.hpp"

namespace virial {

struct Box {
  Vec3 size;            // internal length; meaningful when periodic
  bool periodic = false;
  int dimensions = 3;

  // Wraps a position into [0, L) along each periodic axis.
  Vec3 wrap(Vec3 p) const {
    if (!periodic) return p;
    for (int k = 0; k < dimensions; ++k) {
      double l = size[k];
      double v = std::fmod(p[k], l);
      if (v < 0) v += l;
      if (v >= l) v = 0;  // fmod of -tiny + l rounds to l
      p[k] = v;
    }
    return p;
  }
  // The nearest periodic image of a separation vector.
  Vec3 nearest_image(Vec3 d) const {
    if (!periodic) return d;
    for (int k = 0; k < dimensions; ++k) {
      double l = size[k];
      if (d[k] > 0.5 * l) d[k] -= l;
      else if (d[k] < -0.5 * l) d[k] += l;
    }
    return d;
  }
};

}  // namespace virial
