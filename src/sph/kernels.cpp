// SPH kernels: normalisations, shapes w(q) and dw/dq, names and default neighbour
// numbers. W(r, H) = C_d / H^d * w(q), q = r / H, with H the support radius.
//
// The normalisations C_d = 1 / (S_d int_0^1 q^(d-1) w(q) dq), S_d = 2, 2 pi, 4 pi, were
// integrated exactly (rational arithmetic) for every kernel and dimension:
//   cubic      4/3,       40/(7 pi),        8/pi
//   quintic    243/40,    15309/(478 pi),   2187/(40 pi)
//              (= sigma 3^5 3^d with the usual M6 sigma 1/120, 7/(478 pi), 1/(120 pi) for
//              support 3h: s = r/h = 3q turns (3-s)^5 into 3^5 (1-q)^5 and h^-d into 3^d H^-d)
//   wendland2  5/4,       7/pi,             21/(2 pi)
//   wendland4  3/2,       9/pi,             495/(32 pi)
//   wendland6  55/32,     78/(7 pi),        1365/(64 pi)
// (Dehnen & Aly 2012, Table 1; the 1-D Wendland functions are Wendland's psi_{1,k}, which
// differ from the 2-D / 3-D psi_{3,k}.)
#include "virial/sph/kernels.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "virial/core/errors.hpp"

namespace virial {

namespace {

constexpr double kPi = std::numbers::pi;

void check_dimensions(int dimensions, const char* what) {
  if (dimensions < 1 || dimensions > 3) {
    throw ConfigError(std::string(what) + ": " + std::to_string(dimensions) +
                      " dimensions; use 1, 2 or 3");
  }
}

double normalisation_of(KernelType type, int d) {
  switch (type) {
    case KernelType::Cubic: return d == 1 ? 4.0 / 3.0 : (d == 2 ? 40.0 / (7.0 * kPi) : 8.0 / kPi);
    case KernelType::Quintic:
      return d == 1 ? 243.0 / 40.0 : (d == 2 ? 15309.0 / (478.0 * kPi) : 2187.0 / (40.0 * kPi));
    case KernelType::Wendland2: return d == 1 ? 5.0 / 4.0 : (d == 2 ? 7.0 / kPi : 21.0 / (2.0 * kPi));
    case KernelType::Wendland4: return d == 1 ? 3.0 / 2.0 : (d == 2 ? 9.0 / kPi : 495.0 / (32.0 * kPi));
    case KernelType::Wendland6:
      return d == 1 ? 55.0 / 32.0 : (d == 2 ? 78.0 / (7.0 * kPi) : 1365.0 / (64.0 * kPi));
  }
  throw ConfigError("unknown SPH kernel type");
}

// The 3-D weighted neighbour numbers N_H = 4 pi / 3 H^3 n (n the number density).
// Cubic 48: what GADGET-4 and SWIFT use with the cubic spline (SWIFT's eta = 1.2348 is
// 48 neighbours within H). The others are, approximately, the neighbour numbers Dehnen &
// Aly (2012) recommend: large enough for good convergence while the kernel stays stable
// against pairing (the Wendland kernels are stable for any N_H, the quintic B-spline only
// up to a limiting N_H).
double neighbours_3d(KernelType type) {
  switch (type) {
    case KernelType::Cubic: return 48.0;
    case KernelType::Quintic: return 114.0;
    case KernelType::Wendland2: return 100.0;
    case KernelType::Wendland4: return 200.0;
    case KernelType::Wendland6: return 300.0;
  }
  throw ConfigError("unknown SPH kernel type");
}

}  // namespace

KernelType kernel_from_name(std::string_view name) {
  if (name == "cubic") return KernelType::Cubic;
  if (name == "quintic") return KernelType::Quintic;
  if (name == "wendland2") return KernelType::Wendland2;
  if (name == "wendland4") return KernelType::Wendland4;
  if (name == "wendland6") return KernelType::Wendland6;
  throw ConfigError("SphKernel '" + std::string(name) +
                    "': unknown kernel; use cubic, quintic, wendland2, wendland4 or wendland6");
}

std::string kernel_name(KernelType type) {
  switch (type) {
    case KernelType::Cubic: return "cubic";
    case KernelType::Quintic: return "quintic";
    case KernelType::Wendland2: return "wendland2";
    case KernelType::Wendland4: return "wendland4";
    case KernelType::Wendland6: return "wendland6";
  }
  throw ConfigError("unknown SPH kernel type");
}

double default_neighbour_number(KernelType type, int dimensions) {
  check_dimensions(dimensions, "default_neighbour_number");
  const double n3 = neighbours_3d(type);
  if (dimensions == 3) return n3;
  // The same support in units of the mean particle spacing: H / dx = (3 N3 / (4 pi))^(1/3).
  const double support = std::cbrt(3.0 * n3 / (4.0 * kPi));
  return dimensions == 2 ? kPi * support * support : 2.0 * support;
}

double unit_ball_volume(int dimensions) {
  check_dimensions(dimensions, "unit_ball_volume");
  return dimensions == 1 ? 2.0 : (dimensions == 2 ? kPi : 4.0 * kPi / 3.0);
}

Kernel::Kernel(KernelType type, int dimensions) : type_(type), dimensions_(dimensions), normalisation_(0.0) {
  check_dimensions(dimensions, "SPH kernel");
  normalisation_ = normalisation_of(type, dimensions);
}

}  // namespace virial
