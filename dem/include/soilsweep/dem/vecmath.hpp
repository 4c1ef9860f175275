#pragma once
// Small fixed-size vector and quaternion helpers for the engine (header-only, inlined).
#include <cmath>

namespace soilsweep::dem {

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 operator*(V3 a, double s) { return {s * a.x, s * a.y, s * a.z}; }
inline V3& operator+=(V3& a, V3 b) { a.x += b.x; a.y += b.y; a.z += b.z; return a; }
inline V3& operator-=(V3& a, V3 b) { a.x -= b.x; a.y -= b.y; a.z -= b.z; return a; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double norm(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 normalized(V3 a) { double n = norm(a); return n > 0 ? a * (1.0 / n) : V3{}; }

// Unit quaternion (w, x, y, z), body -> world.
struct Quat {
  double w = 1, x = 0, y = 0, z = 0;
};
inline Quat qmul(Quat a, Quat b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
// (One division per normalisation, as LAMMPS's MathExtra::qnormalize: engine 1.3.)
inline Quat qnormalized(Quat q) {
  const double inv = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}
// Rotation matrix rows of q (row-major 3x3).
struct M33 {
  double m[3][3];
};
inline M33 qmatrix(Quat q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}
inline V3 mul(const M33& a, V3 v) {
  return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z, a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
          a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
}
inline V3 mulT(const M33& a, V3 v) {
  return {a.m[0][0] * v.x + a.m[1][0] * v.y + a.m[2][0] * v.z, a.m[0][1] * v.x + a.m[1][1] * v.y + a.m[2][1] * v.z,
          a.m[0][2] * v.x + a.m[1][2] * v.y + a.m[2][2] * v.z};
}
inline V3 rotate(Quat q, V3 v) { return mul(qmatrix(q), v); }
// World angular velocity from world angular momentum L and the inverse principal inertia Ibi =
// (1/I1, 1/I2, 1/I3) (body frame; multiplied, not divided, since engine 1.3).
inline V3 inverse(V3 Ib) { return {1.0 / Ib.x, 1.0 / Ib.y, 1.0 / Ib.z}; }
inline V3 omega_from_L(const M33& R, V3 L, V3 Ibi) {
  V3 lb = mulT(R, L);
  return mul(R, {lb.x * Ibi.x, lb.y * Ibi.y, lb.z * Ibi.z});
}
inline V3 omega_from_L(Quat q, V3 L, V3 Ibi) { return omega_from_L(qmatrix(q), L, Ibi); }
// Richardson quaternion step (LAMMPS/LIGGGHTS fix rigid): dq/dt = 1/2 omega q, second order; Ibi is
// the inverse principal inertia.
inline Quat richardson(Quat q, V3 L, V3 Ibi, double dt) {
  const double dtq = 0.5 * dt;
  V3 w = omega_from_L(q, L, Ibi);
  Quat wq = qmul({0, w.x, w.y, w.z}, q);
  Quat qfull = qnormalized({q.w + dtq * wq.w, q.x + dtq * wq.x, q.y + dtq * wq.y, q.z + dtq * wq.z});
  Quat qhalf = qnormalized({q.w + 0.5 * dtq * wq.w, q.x + 0.5 * dtq * wq.x, q.y + 0.5 * dtq * wq.y,
                            q.z + 0.5 * dtq * wq.z});
  w = omega_from_L(qhalf, L, Ibi);
  wq = qmul({0, w.x, w.y, w.z}, qhalf);
  qhalf = qnormalized({qhalf.w + 0.5 * dtq * wq.w, qhalf.x + 0.5 * dtq * wq.x, qhalf.y + 0.5 * dtq * wq.y,
                       qhalf.z + 0.5 * dtq * wq.z});
  return qnormalized({2 * qhalf.w - qfull.w, 2 * qhalf.x - qfull.x, 2 * qhalf.y - qfull.y, 2 * qhalf.z - qfull.z});
}

}  // namespace soilsweep::dem
