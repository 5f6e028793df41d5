// SPH kernels W(r, H) with compact support radius H (GADGET's convention: H is the
// `SmoothingLength`, the radius where W reaches 0), normalised in 1, 2 and 3 dimensions.
// Cubic and quintic B-splines (Monaghan 1992; Price 2012) and Wendland C2, C4, C6
// (Wendland 1995; Dehnen & Aly 2012, Table 1), written as W = C_d / H^d * w(q), q = r/H.
#pragma once
#include <string>
#include <string_view>

namespace virial {

enum class KernelType { Cubic, Quintic, Wendland2, Wendland4, Wendland6 };

// "cubic", "quintic", "wendland2", "wendland4", "wendland6"; throws ConfigError otherwise.
KernelType kernel_from_name(std::string_view name);
std::string kernel_name(KernelType type);

// The weighted neighbour number (DesNumNgb) a kernel uses by default in `dimensions`
// dimensions: the same support in units of the particle spacing in every dimension.
double default_neighbour_number(KernelType type, int dimensions);

// Volume of the unit ball in d dimensions: 2, pi, 4 pi / 3.
double unit_ball_volume(int dimensions);

class Kernel {
 public:
  Kernel(KernelType type, int dimensions);
  KernelType type() const { return type_; }
  int dimensions() const { return dimensions_; }

  // w(q) and dw/dq on [0, 1] (0 beyond), without the normalisation.
  double shape(double q) const;
  double shape_derivative(double q) const;

  // W(r, H) and dW/dr (<= 0), in 1 / length^d and 1 / length^(d+1).
  double value(double r, double support) const {
    double inv = 1.0 / support;
    return normalisation_ * power_d(inv) * shape(r * inv);
  }
  double derivative(double r, double support) const {
    double inv = 1.0 / support;
    return normalisation_ * power_d(inv) * inv * shape_derivative(r * inv);
  }
  // dW/dH at fixed r: -(d w + q w') C_d / H^(d+1) (enters the grad-h terms).
  double derivative_support(double r, double support) const {
    double inv = 1.0 / support, q = r * inv;
    return -normalisation_ * power_d(inv) * inv * (dimensions_ * shape(q) + q * shape_derivative(q));
  }
  double normalisation() const { return normalisation_; }  // C_d

 private:
  double power_d(double x) const { return dimensions_ == 3 ? x * x * x : (dimensions_ == 2 ? x * x : x); }
  KernelType type_;
  int dimensions_;
  double normalisation_;
};

}  // namespace virial
