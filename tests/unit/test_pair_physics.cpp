// The physics of one pair, checked against the equations it implements.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/pair_physics.hpp"
#include "virial/sph/kernels.hpp"

using namespace virial;

namespace {
sph::ForceState state(Vec3 x, Vec3 v, double m, double H, double rho, double P) {
  sph::ForceState s{x, v, m, H, rho, P, 1.0, std::sqrt(5.0 / 3.0 * P / rho), 1.0, 1.0, 0, 0, 0};
  s.pressure_term = sph::pressure_term(s);
  return s;
}
}  // namespace

TEST(PairPhysics, ForcesAreEqualAndOppositeAndHeatOnlyApproachingPairs) {
  Kernel kernel(KernelType::Cubic, 3);
  sph::ForceState a = state({0, 0, 0}, {0.3, 0, 0}, 2.0, 1.0, 1.2, 0.7);
  sph::ForceState b = state({0.4, 0.1, -0.2}, {-0.2, 0.1, 0}, 0.5, 1.3, 0.9, 0.4);
  const Vec3 dx = a.position - b.position;
  const double r = norm(dx);
  auto dW = [&](double H) { return kernel.derivative(r, H); };
  auto ab = sph::pair_force(a, b, dx, r, dW(a.support), dW(b.support), 1.0);
  auto ba = sph::pair_force(b, a, dx * -1.0, r, dW(b.support), dW(a.support), 1.0);
  // m_a a_ab = -m_b a_ba (momentum conservation, Springel 2005 eq. 7 is symmetric).
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a.mass * ab.acceleration[k], -b.mass * ba.acceleration[k], 1e-15);
  EXPECT_DOUBLE_EQ(ab.signal_speed, ba.signal_speed);
  EXPECT_GT(ab.entropy_rate, 0);  // approaching: v_ab . x_ab < 0
  // Receding pair: no viscosity, no heating, signal speed c_a + c_b.
  b.velocity = {2.0, 0, 0};
  a.velocity = {-2.0, 0, 0};
  auto receding = sph::pair_force(a, b, dx, r, dW(a.support), dW(b.support), 1.0);
  EXPECT_EQ(receding.entropy_rate, 0.0);
  EXPECT_DOUBLE_EQ(receding.signal_speed, a.sound_speed + b.sound_speed);
}

TEST(PairPhysics, PressureForceMatchesEquation) {
  // Without viscosity (receding), a_ab = -m_b (f_a P_a/rho_a^2 dW_a + f_b P_b/rho_b^2 dW_b) x/r.
  Kernel kernel(KernelType::Wendland2, 3);
  sph::ForceState a = state({0, 0, 0}, {0, 0, 0}, 1.0, 1.0, 1.0, 1.0);
  sph::ForceState b = state({0.5, 0, 0}, {1, 0, 0}, 1.0, 0.8, 2.0, 3.0);
  a.grad_h = 0.9;
  a.pressure_term = sph::pressure_term(a);
  const Vec3 dx = a.position - b.position;
  const double r = 0.5, dWa = kernel.derivative(r, 1.0), dWb = kernel.derivative(r, 0.8);
  auto f = sph::pair_force(a, b, dx, r, dWa, dWb, 1.0);
  const double expected = -1.0 * (0.9 * 1.0 / 1.0 * dWa + 1.0 * 3.0 / 4.0 * dWb) * (-0.5) / 0.5;
  EXPECT_NEAR(f.acceleration.x, expected, 1e-14);
  EXPECT_LT(f.acceleration.x, 0.0);  // pressure pushes a (at x = 0) away from b (at x = 0.5)
  EXPECT_EQ(f.acceleration.y, 0.0);
}

TEST(PairPhysics, CullenDehnenAlphaRisesInShocksAndDecaysOnItsTimescale) {
  const double alpha_max = 1.0, alpha_min = 0.02, H = 0.1, c = 1.0, vsig = 2.0, dt = 0.01;
  // A strongly steepening compression: alpha_loc close to alpha_max, alpha jumps there.
  double a = sph::cullen_dehnen_alpha(0.02, -1.0, -101.0, 0.0, c, vsig, H, dt, alpha_max, alpha_min);
  const double floor = 1e-4 * c / H, xi = 101.0 * 101.0 / (101.0 * 101.0 + floor * floor);
  const double indicator = xi * 10000.0, h2a = H * H * indicator;
  EXPECT_NEAR(a, alpha_max * h2a / (vsig * vsig + h2a), 1e-14);
  // No compression: exponential decay to the floor's side with tau = H / (2 0.05 v_sig).
  double decayed = sph::cullen_dehnen_alpha(0.8, 0.0, 0.0, 0.0, c, vsig, H, dt, alpha_max, alpha_min);
  EXPECT_NEAR(decayed, 0.8 * std::exp(-dt / (H / (2 * 0.05 * vsig))), 1e-14);
  // Never below the floor; expansion (d div v / dt > 0) does not raise it.
  EXPECT_DOUBLE_EQ(sph::cullen_dehnen_alpha(0.02, 0.0, 5.0, 0.0, c, vsig, H, 1.0, alpha_max, alpha_min), alpha_min);
  // A shearing flow (curl >> div) is limited.
  double shear = sph::cullen_dehnen_alpha(0.02, -1.0, -101.0, 1e4, c, vsig, H, dt, alpha_max, alpha_min);
  EXPECT_LT(shear, 0.2 * a);
}
