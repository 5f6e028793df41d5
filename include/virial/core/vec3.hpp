// A 3-vector of doubles: positions, velocities, accelerations. Stored as three adjacent
// doubles, so a Vec3 field is an (N,3) array in HDF5 without conversion.
#pragma once
#include <cmath>

namespace virial {

struct Vec3 {
  double x = 0, y = 0, z = 0;

  double& operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
  double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
  Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
  friend Vec3 operator+(Vec3 a, const Vec3& b) { return a += b; }
  friend Vec3 operator-(Vec3 a, const Vec3& b) { return a -= b; }
  friend Vec3 operator*(Vec3 a, double s) { return a *= s; }
  friend Vec3 operator*(double s, Vec3 a) { return a *= s; }
  friend double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
  friend double norm2(const Vec3& a) { return dot(a, a); }
  friend double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
};
static_assert(sizeof(Vec3) == 3 * sizeof(double));

}  // namespace virial
