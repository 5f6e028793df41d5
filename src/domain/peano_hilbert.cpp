#include "virial/domain/peano_hilbert.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace virial {
namespace {

// Skilling's transform between axes and the "transposed" Hilbert index, in place.
void axes_to_transpose(std::uint32_t x[3]) {
  const std::uint32_t top = 1u << (kHilbertBits - 1);
  for (std::uint32_t q = top; q > 1; q >>= 1) {  // inverse undo
    std::uint32_t p = q - 1;
    for (int i = 0; i < 3; ++i) {
      if (x[i] & q) {
        x[0] ^= p;
      } else {
        std::uint32_t t = (x[0] ^ x[i]) & p;
        x[0] ^= t;
        x[i] ^= t;
      }
    }
  }
  for (int i = 1; i < 3; ++i) x[i] ^= x[i - 1];  // Gray encode
  std::uint32_t t = 0;
  for (std::uint32_t q = top; q > 1; q >>= 1)
    if (x[2] & q) t ^= q - 1;
  for (int i = 0; i < 3; ++i) x[i] ^= t;
}

void transpose_to_axes(std::uint32_t x[3]) {
  const std::uint32_t n = 2u << (kHilbertBits - 1);
  std::uint32_t t = x[2] >> 1;  // Gray decode
  for (int i = 2; i > 0; --i) x[i] ^= x[i - 1];
  x[0] ^= t;
  for (std::uint32_t q = 2; q != n; q <<= 1) {  // undo excess work
    std::uint32_t p = q - 1;
    for (int i = 2; i >= 0; --i) {
      if (x[i] & q) {
        x[0] ^= p;
      } else {
        std::uint32_t s = (x[0] ^ x[i]) & p;
        x[0] ^= s;
        x[i] ^= s;
      }
    }
  }
}

// The curve's definition: Skilling's transform, then the interleave. Evaluated only to
// derive HilbertMachine's tables, so kept in its plain form.
std::uint64_t skilling_key(std::uint32_t ix, std::uint32_t iy, std::uint32_t iz) {
  std::uint32_t x[3] = {ix, iy, iz};
  axes_to_transpose(x);
  // Interleave: bit b of the key triple comes from bit b of x[0], x[1], x[2].
  std::uint64_t key = 0;
  for (int b = kHilbertBits - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i) key = (key << 1) | ((x[i] >> b) & 1u);
  return key;
}

// The same curve as a state machine: the curve is self-similar, so the key's 3-bit digit
// at each level follows from the octant of the cell at that level and the orientation
// (state) of the sub-curve it is in. The tables are derived once from skilling_key: a
// state is told apart by the digits its sub-cube's cells get two levels further down,
// and each octant's digit and next state are read off the slow key.
struct HilbertMachine {
  std::vector<std::array<std::uint8_t, 8>> digit, next;
  // Two levels a step, composed from the tables above: index 8 o1 + o2 for the octants
  // of the upper and the lower level (half the dependent table look-ups per key).
  std::vector<std::array<std::uint8_t, 64>> digit_pair, next_pair;

  static int digit_at(std::uint64_t key, int level) {  // level 1 = the top digit
    return static_cast<int>((key >> (3 * (kHilbertBits - level))) & 7u);
  }
  // The key of the lowest corner of a cell given by its top `level` bits per axis.
  static std::uint64_t corner_key(const std::array<std::uint32_t, 3>& cell, int level) {
    const int shift = kHilbertBits - level;
    return skilling_key(cell[0] << shift, cell[1] << shift, cell[2] << shift);
  }
  static std::array<std::uint32_t, 3> child(const std::array<std::uint32_t, 3>& cell, int octant) {
    return {2 * cell[0] + ((octant >> 2) & 1u), 2 * cell[1] + ((octant >> 1) & 1u), 2 * cell[2] + (octant & 1u)};
  }
  static std::array<int, 64> signature(const std::array<std::uint32_t, 3>& cell, int level) {
    std::array<int, 64> sig{};
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) {
        const std::uint64_t key = corner_key(child(child(cell, a), b), level + 2);
        sig[8 * a + b] = 8 * digit_at(key, level + 1) + digit_at(key, level + 2);
      }
    return sig;
  }

  HilbertMachine() {
    struct Representative {
      std::array<std::uint32_t, 3> cell;
      int level;
    };
    std::vector<Representative> states{{{0, 0, 0}, 0}};
    std::vector<std::array<int, 64>> signatures{signature({0, 0, 0}, 0)};
    for (std::size_t s = 0; s < states.size(); ++s) {
      const Representative rep = states[s];
      digit.emplace_back();
      next.emplace_back();
      for (int o = 0; o < 8; ++o) {
        const auto cell = child(rep.cell, o);
        digit[s][o] = static_cast<std::uint8_t>(digit_at(corner_key(cell, rep.level + 1), rep.level + 1));
        const auto sig = signature(cell, rep.level + 1);
        std::size_t id = std::find(signatures.begin(), signatures.end(), sig) - signatures.begin();
        if (id == signatures.size()) {
          signatures.push_back(sig);
          states.push_back({cell, rep.level + 1});
        }
        next[s][o] = static_cast<std::uint8_t>(id);
      }
    }
    digit_pair.resize(states.size());
    next_pair.resize(states.size());
    for (std::size_t s = 0; s < states.size(); ++s)
      for (int o1 = 0; o1 < 8; ++o1)
        for (int o2 = 0; o2 < 8; ++o2) {
          const unsigned middle = next[s][o1];
          digit_pair[s][8 * o1 + o2] = static_cast<std::uint8_t>((digit[s][o1] << 3) | digit[middle][o2]);
          next_pair[s][8 * o1 + o2] = next[middle][o2];
        }
  }
};

}  // namespace

std::uint64_t hilbert_key(std::uint32_t ix, std::uint32_t iy, std::uint32_t iz) {
  static const HilbertMachine machine;  // derived at first use (thread-safe static)
  auto octant = [&](int b) { return (((ix >> b) & 1u) << 2) | (((iy >> b) & 1u) << 1) | ((iz >> b) & 1u); };
  std::uint64_t key = 0;
  unsigned state = 0;
  int b = kHilbertBits - 1;
  if (kHilbertBits % 2 == 1) {  // the top level alone, then pairs of levels
    key = machine.digit[0][octant(b)];
    state = machine.next[0][octant(b)];
    --b;
  }
  for (; b > 0; b -= 2) {
    const unsigned pair = 8 * octant(b) + octant(b - 1);
    key = (key << 6) | machine.digit_pair[state][pair];
    state = machine.next_pair[state][pair];
  }
  return key;
}

std::array<std::uint32_t, 3> hilbert_cell(std::uint64_t key) {
  std::uint32_t x[3] = {0, 0, 0};
  int bit = 3 * kHilbertBits - 1;
  for (int b = kHilbertBits - 1; b >= 0; --b)
    for (int i = 0; i < 3; ++i, --bit) x[i] |= static_cast<std::uint32_t>((key >> bit) & 1u) << b;
  transpose_to_axes(x);
  return {x[0], x[1], x[2]};
}

std::uint64_t HilbertMapping::key(const Vec3& p) const {
  std::uint32_t cell[3];
  const double scale = kHilbertCells / side;
  for (int k = 0; k < 3; ++k) {
    double c = std::floor((p[k] - origin[k]) * scale);
    c = std::clamp(c, 0.0, static_cast<double>(kHilbertCells - 1));
    cell[k] = static_cast<std::uint32_t>(c);
  }
  return hilbert_key(cell[0], cell[1], cell[2]);
}

}  // namespace virial
