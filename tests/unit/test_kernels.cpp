// Tests of the SPH kernels: normalisation by quadrature, derivatives against finite
// differences, continuity at the spline joins, edge values, lattice density sums and the
// names / default neighbour numbers. Every reference number is exact (rational) or was
// computed independently (Python / mpmath), never taken from the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "virial/core/errors.hpp"
#include "virial/sph/kernels.hpp"

namespace {

using virial::ConfigError;
using virial::Kernel;
using virial::KernelType;

constexpr double kPi = std::numbers::pi;
const KernelType kAllTypes[] = {KernelType::Cubic, KernelType::Quintic, KernelType::Wendland2,
                                KernelType::Wendland4, KernelType::Wendland6};

std::string label(KernelType type, int d) { return virial::kernel_name(type) + " " + std::to_string(d) + "-D"; }

// Gauss-Legendre nodes and weights on [-1, 1] by Newton iteration on P_n.
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    // Recompute P_n' at the converged node for the weight.
    double p0 = 1.0, p1 = z;
    for (int k = 2; k <= n; ++k) {
      double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    dp = n * (z * p1 - p0) / (z * z - 1.0);
    x[i] = z;
    w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

double shell_measure(int d, double r) { return d == 1 ? 2.0 : (d == 2 ? 2.0 * kPi * r : 4.0 * kPi * r * r); }

// The integral of W(|x|, H) over the d-dimensional ball of radius H, by composite
// 8-point Gauss-Legendre on 60 equal panels of [0, H] (the spline joins at H/3, H/2 and
// 2H/3 fall on panel edges, so every panel integrates a polynomial).
double kernel_integral(const Kernel& kernel, double support) {
  std::vector<double> x, w;
  gauss_legendre(8, x, w);
  const int panels = 60;
  const int d = kernel.dimensions();
  const double width = support / panels;
  double sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = (p + 0.5) * width;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double r = mid + 0.5 * width * x[k];
      sum += 0.5 * width * w[k] * shell_measure(d, r) * kernel.value(r, support);
    }
  }
  return sum;
}

}  // namespace

TEST(GaussLegendre, IntegratesPolynomialsExactly) {
  std::vector<double> x, w;
  gauss_legendre(8, x, w);
  // Degree 15 is exact for 8 points: int_{-1}^{1} z^14 dz = 2/15.
  double s0 = 0.0, s14 = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    s0 += w[k];
    s14 += w[k] * std::pow(x[k], 14);
  }
  EXPECT_NEAR(s0, 2.0, 1e-14);
  EXPECT_NEAR(s14, 2.0 / 15.0, 1e-14);
}

TEST(Kernels, NormalisationIntegratesToOne) {
  for (KernelType type : kAllTypes) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(type, d);
      for (double support : {1.0, 1.7, 0.03}) {
        EXPECT_NEAR(kernel_integral(kernel, support), 1.0, 1e-10) << label(type, d) << " H = " << support;
      }
    }
  }
}

// The closed forms, from exact rational integration (SymPy) of S_d int q^(d-1) w dq.
TEST(Kernels, NormalisationConstants) {
  struct Case {
    KernelType type;
    double c1, c2, c3;
  };
  const Case cases[] = {
      {KernelType::Cubic, 4.0 / 3.0, 40.0 / (7.0 * kPi), 8.0 / kPi},
      {KernelType::Quintic, 243.0 / 40.0, 15309.0 / (478.0 * kPi), 2187.0 / (40.0 * kPi)},
      {KernelType::Wendland2, 5.0 / 4.0, 7.0 / kPi, 21.0 / (2.0 * kPi)},
      {KernelType::Wendland4, 3.0 / 2.0, 9.0 / kPi, 495.0 / (32.0 * kPi)},
      {KernelType::Wendland6, 55.0 / 32.0, 78.0 / (7.0 * kPi), 1365.0 / (64.0 * kPi)},
  };
  for (const Case& c : cases) {
    EXPECT_NEAR(Kernel(c.type, 1).normalisation(), c.c1, 1e-14 * c.c1) << label(c.type, 1);
    EXPECT_NEAR(Kernel(c.type, 2).normalisation(), c.c2, 1e-14 * c.c2) << label(c.type, 2);
    EXPECT_NEAR(Kernel(c.type, 3).normalisation(), c.c3, 1e-14 * c.c3) << label(c.type, 3);
  }
  // Quintic: C_d = sigma_d 3^5 3^d with the M6 sigma for s = r/h in [0, 3].
  EXPECT_NEAR(Kernel(KernelType::Quintic, 1).normalisation(), 243.0 * 3.0 / 120.0, 1e-13);
  EXPECT_NEAR(Kernel(KernelType::Quintic, 2).normalisation(), 243.0 * 9.0 * 7.0 / (478.0 * kPi), 1e-13);
  EXPECT_NEAR(Kernel(KernelType::Quintic, 3).normalisation(), 243.0 * 27.0 / (120.0 * kPi), 1e-13);
}

TEST(Kernels, ShapeDerivativeMatchesFiniteDifference) {
  const double h = 1e-5;
  for (KernelType type : kAllTypes) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(type, d);
      for (int i = 0; i < 400; ++i) {
        const double q = (i + 0.5) / 400.0;
        const double fd = (kernel.shape(q + h) - kernel.shape(q - h)) / (2.0 * h);
        const double dw = kernel.shape_derivative(q);
        EXPECT_NEAR(dw, fd, 1e-6 * std::max(1.0, std::abs(fd))) << label(type, d) << " q = " << q;
      }
    }
  }
}

TEST(Kernels, RadialAndSupportDerivativesMatchFiniteDifferences) {
  const double support = 1.3;
  for (KernelType type : kAllTypes) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(type, d);
      const double scale = kernel.normalisation() / std::pow(support, d + 1);  // typical |dW/dr|
      for (int i = 0; i < 100; ++i) {
        const double r = (i + 0.37) / 100.0 * support;
        const double hr = 1e-6 * support;
        const double fd_r = (kernel.value(r + hr, support) - kernel.value(r - hr, support)) / (2.0 * hr);
        EXPECT_NEAR(kernel.derivative(r, support), fd_r, 1e-6 * scale) << label(type, d) << " r = " << r;
        EXPECT_LE(kernel.derivative(r, support), 0.0) << label(type, d) << " r = " << r;
        const double fd_h = (kernel.value(r, support + hr) - kernel.value(r, support - hr)) / (2.0 * hr);
        EXPECT_NEAR(kernel.derivative_support(r, support), fd_h, 1e-6 * scale) << label(type, d) << " r = " << r;
      }
      // Outside the support everything vanishes.
      EXPECT_EQ(kernel.value(support, support), 0.0);
      EXPECT_EQ(kernel.value(2.0 * support, support), 0.0);
      EXPECT_EQ(kernel.derivative(1.5 * support, support), 0.0);
      EXPECT_EQ(kernel.derivative_support(1.5 * support, support), 0.0);
    }
  }
}

// dW/dH = -(d W + r dW/dr) / H follows from W = C / H^d w(r / H); at r = 0 it is -d W / H.
TEST(Kernels, SupportDerivativeAtOrigin) {
  for (KernelType type : kAllTypes) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(type, d);
      const double support = 0.8;
      EXPECT_NEAR(kernel.derivative_support(0.0, support), -d * kernel.value(0.0, support) / support,
                  1e-13 * kernel.value(0.0, support))
          << label(type, d);
    }
  }
}

TEST(Kernels, EdgeAndCentreValues) {
  for (KernelType type : kAllTypes) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(type, d);
      EXPECT_EQ(kernel.shape(1.0), 0.0) << label(type, d);
      EXPECT_EQ(kernel.shape_derivative(1.0), 0.0) << label(type, d);
      EXPECT_EQ(kernel.shape(1.5), 0.0) << label(type, d);
      EXPECT_EQ(kernel.shape_derivative(7.0), 0.0) << label(type, d);
      const double below = std::nextafter(1.0, 0.0);
      EXPECT_NEAR(kernel.shape(below), 0.0, 1e-15) << label(type, d);
      EXPECT_NEAR(kernel.shape_derivative(below), 0.0, 1e-15) << label(type, d);
      EXPECT_EQ(kernel.shape_derivative(0.0), 0.0) << label(type, d);
      // The centre value: 1 for the cubic and Wendland shapes, 1 - 6 (2/3)^5 + 15 (1/3)^5 = 22/81 for the quintic.
      EXPECT_NEAR(kernel.shape(0.0), type == KernelType::Quintic ? 22.0 / 81.0 : 1.0, 1e-15) << label(type, d);
    }
  }
}

TEST(Kernels, PositiveAndDecreasingInside) {
  for (KernelType type : kAllTypes) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(type, d);
      std::vector<double> qs;
      for (int i = 1; i < 1000; ++i) qs.push_back(i / 1000.0);
      for (double q : {1e-9, 1.0 - 1e-4, 1.0 - 1e-5}) qs.push_back(q);
      for (double q : qs) {
        EXPECT_GT(kernel.shape(q), 0.0) << label(type, d) << " q = " << q;
        EXPECT_GT(kernel.value(q * 2.0, 2.0), 0.0) << label(type, d) << " q = " << q;
        EXPECT_LT(kernel.shape_derivative(q), 0.0) << label(type, d) << " q = " << q;
      }
    }
  }
}

// The spline joins: exact values from the piece formulas, and w, w', w'' continuous.
TEST(Kernels, SplineJoinsAreSmooth) {
  struct Join {
    KernelType type;
    double q, w, dw;
  };
  const Join joins[] = {
      {KernelType::Cubic, 0.5, 0.25, -1.5},                             // 2 (1/2)^3, -6 (1/2)^2
      {KernelType::Quintic, 1.0 / 3.0, 26.0 / 243.0, -50.0 / 81.0},     // (2/3)^5 - 6 (1/3)^5
      {KernelType::Quintic, 2.0 / 3.0, 1.0 / 243.0, -5.0 / 81.0},       // (1/3)^5
  };
  for (const Join& j : joins) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(j.type, d);
      for (double delta : {0.0, 1e-12, -1e-12}) {
        EXPECT_NEAR(kernel.shape(j.q + delta), j.w, 1e-11) << label(j.type, d) << " q = " << j.q;
        EXPECT_NEAR(kernel.shape_derivative(j.q + delta), j.dw, 1e-11) << label(j.type, d) << " q = " << j.q;
      }
      // w'' from one-sided differences of w' on either side agrees (the spline is C2).
      const double h = 1e-6;
      const double left = (kernel.shape_derivative(j.q - h) - kernel.shape_derivative(j.q - 2 * h)) / h;
      const double right = (kernel.shape_derivative(j.q + 2 * h) - kernel.shape_derivative(j.q + h)) / h;
      EXPECT_NEAR(left, right, 1e-4) << label(j.type, d) << " q = " << j.q;
    }
  }
}

// Density sum_j W(r_j, H) at a lattice point of a unit-spacing lattice (rho = m = 1) with H
// from the default neighbour number (N_H = V_d H^d). Reference values from an independent
// Python summation; the deviations from 1 are the kernels' own lattice errors: the cubic
// spline at 48 neighbours is off by 0.4 % in 3-D and the Wendland C2 kernel, whose
// self-contribution bias decays slowly with N_H (Dehnen & Aly 2012), by up to 0.6 %.
TEST(Kernels, LatticeDensitySums) {
  struct Case {
    KernelType type;
    double reference[3];
    double bound;  // on |rho - 1|
  };
  const Case cases[] = {
      {KernelType::Cubic, {1.0006883824581927, 1.001395051498169, 1.003979705079692}, 5e-3},
      {KernelType::Quintic, {1.0000000000000715, 1.0000670412240813, 0.9999881364507957}, 1e-3},
      {KernelType::Wendland2, {1.0033618238333486, 1.0058961861475348, 1.0036966892419963}, 7e-3},
      {KernelType::Wendland4, {1.000316473921497, 1.0008348020240283, 1.0006095598757683}, 1e-3},
      {KernelType::Wendland6, {1.0000593416130177, 1.0001854969429789, 1.0001508377784898}, 1e-3},
  };
  for (const Case& c : cases) {
    for (int d = 1; d <= 3; ++d) {
      Kernel kernel(c.type, d);
      const double ngb = virial::default_neighbour_number(c.type, d);
      const double support = std::pow(ngb / virial::unit_ball_volume(d), 1.0 / d);
      const int n = static_cast<int>(std::ceil(support)) + 1;
      const int ny = d >= 2 ? n : 0, nz = d >= 3 ? n : 0;
      double rho = 0.0;
      for (int i = -n; i <= n; ++i)
        for (int j = -ny; j <= ny; ++j)
          for (int k = -nz; k <= nz; ++k) rho += kernel.value(std::sqrt(double(i * i + j * j + k * k)), support);
      EXPECT_NEAR(rho, c.reference[d - 1], 1e-12) << label(c.type, d);
      EXPECT_NEAR(rho, 1.0, c.bound) << label(c.type, d);
    }
  }
}

// With more neighbours the lattice error of the smooth kernels shrinks well below 1e-3:
// a check that the sums converge to 1 and are not merely close by accident.
TEST(Kernels, LatticeSumConvergesWithSupport) {
  for (KernelType type : {KernelType::Quintic, KernelType::Wendland4, KernelType::Wendland6}) {
    Kernel kernel(type, 2);
    const double support = 7.3;
    const int n = 9;
    double rho = 0.0;
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j) rho += kernel.value(std::sqrt(double(i * i + j * j)), support);
    EXPECT_NEAR(rho, 1.0, 5e-5) << label(type, 2);  // Python: 3.4e-6, 5.9e-6, 1.2e-6
  }
}

TEST(Kernels, DefaultNeighbourNumbers) {
  // 3-D choices; 2-D pi x^2 and 1-D 2 x with x = (3 N3 / (4 pi))^(1/3) (mpmath, 20 digits).
  struct Case {
    KernelType type;
    double n1, n2, n3;
  };
  const Case cases[] = {
      {KernelType::Cubic, 4.5090066071473064665, 15.968040473897625491, 48.0},
      {KernelType::Quintic, 6.0159203323050076654, 28.424578543991643681, 114.0},
      {KernelType::Wendland2, 5.758823822969721861, 26.046985393390224962, 100.0},
      {KernelType::Wendland4, 7.2556633571956191621, 41.347012014067969134, 200.0},
      {KernelType::Wendland6, 8.3056611841541481925, 54.179912956060243782, 300.0},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(virial::default_neighbour_number(c.type, 3), c.n3) << virial::kernel_name(c.type);
    EXPECT_NEAR(virial::default_neighbour_number(c.type, 2), c.n2, 1e-13 * c.n2) << virial::kernel_name(c.type);
    EXPECT_NEAR(virial::default_neighbour_number(c.type, 1), c.n1, 1e-13 * c.n1) << virial::kernel_name(c.type);
  }
  EXPECT_THROW(virial::default_neighbour_number(KernelType::Cubic, 0), ConfigError);
  EXPECT_THROW(virial::default_neighbour_number(KernelType::Cubic, 4), ConfigError);
}

TEST(Kernels, UnitBallVolume) {
  EXPECT_DOUBLE_EQ(virial::unit_ball_volume(1), 2.0);
  EXPECT_DOUBLE_EQ(virial::unit_ball_volume(2), kPi);
  EXPECT_DOUBLE_EQ(virial::unit_ball_volume(3), 4.0 * kPi / 3.0);
}

TEST(Kernels, NamesRoundTrip) {
  const char* names[] = {"cubic", "quintic", "wendland2", "wendland4", "wendland6"};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(virial::kernel_from_name(names[i]), kAllTypes[i]);
    EXPECT_EQ(virial::kernel_name(kAllTypes[i]), names[i]);
    EXPECT_EQ(virial::kernel_from_name(virial::kernel_name(kAllTypes[i])), kAllTypes[i]);
  }
}

TEST(Kernels, BadNameNamesTheAllowedOnes) {
  for (const char* bad : {"gaussian", "", "Cubic", "wendland", "wendland8"}) {
    try {
      virial::kernel_from_name(bad);
      ADD_FAILURE() << "no exception for '" << bad << "'";
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("'" + std::string(bad) + "'"), std::string::npos) << message;
      for (const char* allowed : {"cubic", "quintic", "wendland2", "wendland4", "wendland6"}) {
        EXPECT_NE(message.find(allowed), std::string::npos) << message;
      }
    }
  }
}

TEST(Kernels, ConstructorRejectsBadDimensions) {
  EXPECT_THROW(Kernel(KernelType::Cubic, 0), ConfigError);
  EXPECT_THROW(Kernel(KernelType::Wendland2, 4), ConfigError);
  Kernel kernel(KernelType::Wendland4, 2);
  EXPECT_EQ(kernel.type(), KernelType::Wendland4);
  EXPECT_EQ(kernel.dimensions(), 2);
}
