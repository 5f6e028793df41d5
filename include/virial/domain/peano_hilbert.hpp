// 64-bit Peano-Hilbert keys: 21 bits per dimension on a 2^21 grid over a cube, so that
// particles close on the curve are close in space (Skilling 2004, "Programming the
// Hilbert curve", AIP Conf. Proc. 707, 381).
#pragma once
#include <array>
#include <cstdint>

#include "virial/core/vec3.hpp"

namespace virial {

inline constexpr int kHilbertBits = 21;  // per dimension; 63 bits in a key
inline constexpr std::uint32_t kHilbertCells = 1u << kHilbertBits;

// Key of the cell (ix, iy, iz), each in [0, 2^21).
std::uint64_t hilbert_key(std::uint32_t ix, std::uint32_t iy, std::uint32_t iz);
// The cell of a key: the inverse of hilbert_key.
std::array<std::uint32_t, 3> hilbert_cell(std::uint64_t key);

// Maps positions inside the cube [origin, origin + side)^3 to keys.
struct HilbertMapping {
  Vec3 origin;
  double side = 1;
  std::uint64_t key(const Vec3& p) const;
};

}  // namespace virial
