#pragma once
// Planar rigid-body kinematics in the vertical (x, z) plane.
//
// A body's generalized coordinates are q = (x, z, theta) of its reference point (its centre of
// gravity) in the earth frame. theta is a rotation about +y (y to port), so with x forward and
// z up a positive theta turns the body's +x axis downward (bow down, foil nose down).
// Body-to-earth rotation of a body-frame vector r = (r_x, r_z):
//     R(theta) r = ( c r_x + s r_z,  -s r_x + c r_z ),   c = cos theta, s = sin theta.
#include <Eigen/Core>
#include <cmath>

#include "core/fast_math.hpp"

namespace wavecat {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

struct Rot2 {
  double c = 1, s = 0;
  Rot2() = default;  ///< identity
  explicit Rot2(double theta) { fast_sincos(theta, s, c); }
  Rot2(double c_, double s_) : c(c_), s(s_) {}
  /// R r: body vector to earth. Vectors are (x, z) stored as [0], [1].
  Vec2 apply(const Vec2& r) const { return {c * r[0] + s * r[1], -s * r[0] + c * r[1]}; }
  /// R' r = dR/dtheta r (earth): velocity of a body point per unit theta-rate.
  Vec2 dapply(const Vec2& r) const { return {-s * r[0] + c * r[1], -c * r[0] - s * r[1]}; }
  /// R^T e: earth vector to body.
  Vec2 inverse(const Vec2& e) const { return {c * e[0] - s * e[1], s * e[0] + c * e[1]}; }
  Vec2 chord() const { return {c, -s}; }   ///< body +x in earth
  Vec2 normal() const { return {s, c}; }   ///< body +z in earth
};

/// Position, velocity and velocity-product acceleration (the part not multiplied by q-ddot) of a
/// body-fixed point r.
struct PointKinematics {
  Vec2 p, v, a_vp, dp_dtheta;
};

inline PointKinematics point_kinematics(const Vec3& q, const Vec3& qd, const Rot2& R,
                                        const Vec2& r) {
  PointKinematics k;
  const Vec2 Rr = R.apply(r);
  k.dp_dtheta = R.dapply(r);
  k.p = Vec2(q[0], q[1]) + Rr;
  k.v = Vec2(qd[0], qd[1]) + qd[2] * k.dp_dtheta;
  k.a_vp = -qd[2] * qd[2] * Rr;
  return k;
}

/// Generalized force (on x, z, theta) of an earth-frame force F applied at a body point whose
/// position derivative w.r.t. theta is dp_dtheta.
inline Vec3 generalized_force(const Vec2& F, const Vec2& dp_dtheta) {
  return {F[0], F[1], dp_dtheta.dot(F)};
}

}  // namespace wavecat
