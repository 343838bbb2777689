#pragma once
// Planar multibody system of NB rigid bodies joined by NH revolute hinges, in absolute
// coordinates with Lagrange multipliers (the paper's eqs. (1)-(9)):
//
//     M q'' + C_q^T lambda = f,        C_q q'' = gamma,
//     gamma = -(C_q q')_q q'  (scleronomic hinges: no explicit time dependence),
//
// and, after each integration step, the Newton projection of positions C(q + dq) = 0 with
// C_q dq = -C(q) (eqs. (6)-(9)) and of velocities onto C_q q' = 0. Mass matrix blocks are 3x3 per
// body (rigid plus added mass, configuration-dependent); the solve eliminates q'' body by body,
// so it costs three closed-form 3x3 inversions and one (2 NH)x(2 NH) Cholesky.
//
// Hinge h joins point r_a (body frame of body a) to point r_b (body frame of body b):
//     C_h(q) = p_a(q_a) - p_b(q_b) = 0   (2 equations).
// lambda_h (earth frame, N) is then the force exerted by body a on body b at the hinge.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>

#include "multibody/planar.hpp"

namespace wavecat {

struct Hinge {
  int body_a = 0, body_b = 1;
  Vec2 r_a = Vec2::Zero(), r_b = Vec2::Zero();
};

template <int NB, int NH>
class HingedSystem {
 public:
  static constexpr int NQ = 3 * NB;
  static constexpr int NC = 2 * NH;
  using VecQ = Eigen::Matrix<double, NQ, 1>;
  using VecC = Eigen::Matrix<double, NC, 1>;
  using MatCQ = Eigen::Matrix<double, NC, NQ>;

  std::array<Hinge, NH> hinges;

  using MatCC = Eigen::Matrix<double, NC, NC>;
  using Rotations = std::array<Rot2, NB>;

  /// The bodies' rotations at q (one sin/cos pair per body).
  static Rotations rotations(const VecQ& q) {
    Rotations R{};
    for (int b = 0; b < NB; ++b) R[b] = Rot2(q[3 * b + 2]);
    return R;
  }

  /// Constraint residual C(q), m.
  VecC residual(const VecQ& q) const { return residual(q, rotations(q)); }

  /// Constraint residual C(q), m, with the bodies' rotations R at q.
  VecC residual(const VecQ& q, const Rotations& R) const {
    VecC C;
    for (int h = 0; h < NH; ++h) {
      const Hinge& H = hinges[h];
      const Vec2 pa = q.template segment<2>(3 * H.body_a) + R[H.body_a].apply(H.r_a);
      const Vec2 pb = q.template segment<2>(3 * H.body_b) + R[H.body_b].apply(H.r_b);
      C.template segment<2>(2 * h) = pa - pb;
    }
    return C;
  }

  /// Solves S x = b in place for a symmetric positive definite S (NC = 2 NH) by a block LDL^T
  /// factorisation with the hinges' 2x2 blocks as pivots, each inverted in closed form: one
  /// division per hinge and no square roots. The scalar Cholesky it replaces was a chain of four
  /// square roots and twelve divisions, latency-bound at ~15 % of a forecast. Returns false if a
  /// pivot is not positive definite to round-off (relative to the diagonal of S).
  static bool cholesky_solve(const MatCC& S, VecC& b) {
    struct M2 {
      double a = 0, b = 0, c = 0, d = 0;  // [a b; c d]
    };
    auto block = [&](int i, int j) {
      return M2{S(2 * i, 2 * j), S(2 * i, 2 * j + 1), S(2 * i + 1, 2 * j), S(2 * i + 1, 2 * j + 1)};
    };
    auto mul = [](const M2& x, const M2& y) {
      return M2{x.a * y.a + x.b * y.c, x.a * y.b + x.b * y.d, x.c * y.a + x.d * y.c,
                x.c * y.b + x.d * y.d};
    };
    auto mul_t = [](const M2& x, const M2& y) {  // x y^T
      return M2{x.a * y.a + x.b * y.b, x.a * y.c + x.b * y.d, x.c * y.a + x.d * y.b,
                x.c * y.c + x.d * y.d};
    };
    auto sub = [](M2& x, const M2& y) { x.a -= y.a; x.b -= y.b; x.c -= y.c; x.d -= y.d; };
    M2 L[NH][NH], Dinv[NH], D[NH];
    for (int j = 0; j < NH; ++j) {
      M2 Dj = block(j, j);
      for (int k = 0; k < j; ++k) sub(Dj, mul_t(mul(L[j][k], D[k]), L[j][k]));
      const double det = Dj.a * Dj.d - Dj.b * Dj.c;
      const double scale = std::abs(S(2 * j, 2 * j)) * std::abs(S(2 * j + 1, 2 * j + 1));
      if (!(Dj.a > 1e-14 * std::abs(S(2 * j, 2 * j))) || !(det > 1e-14 * scale)) return false;
      const double r = 1.0 / det;
      D[j] = Dj;
      Dinv[j] = M2{Dj.d * r, -Dj.b * r, -Dj.c * r, Dj.a * r};
      for (int i = j + 1; i < NH; ++i) {
        M2 x = block(i, j);
        for (int k = 0; k < j; ++k) sub(x, mul_t(mul(L[i][k], D[k]), L[j][k]));
        L[i][j] = mul(x, Dinv[j]);
      }
    }
    double y[NC];
    for (int i = 0; i < NH; ++i) {  // L y = b (unit block diagonal)
      double y0 = b[2 * i], y1 = b[2 * i + 1];
      for (int k = 0; k < i; ++k) {
        y0 -= L[i][k].a * y[2 * k] + L[i][k].b * y[2 * k + 1];
        y1 -= L[i][k].c * y[2 * k] + L[i][k].d * y[2 * k + 1];
      }
      y[2 * i] = y0;
      y[2 * i + 1] = y1;
    }
    for (int i = NH - 1; i >= 0; --i) {  // L^T x = D^-1 y
      double z0 = Dinv[i].a * y[2 * i] + Dinv[i].b * y[2 * i + 1];
      double z1 = Dinv[i].c * y[2 * i] + Dinv[i].d * y[2 * i + 1];
      for (int k = i + 1; k < NH; ++k) {
        z0 -= L[k][i].a * b[2 * k] + L[k][i].c * b[2 * k + 1];
        z1 -= L[k][i].b * b[2 * k] + L[k][i].d * b[2 * k + 1];
      }
      b[2 * i] = z0;
      b[2 * i + 1] = z1;
    }
    return true;
  }

  /// Jacobian C_q and gamma at (q, q'). `R` (optional): the bodies' rotations at q, when the
  /// caller has them already (saves a sin/cos pair per body).
  void jacobian(const VecQ& q, const VecQ& qd, MatCQ& Cq, VecC* gamma,
                const std::array<Rot2, NB>* R = nullptr) const {
    Cq.setZero();
    for (int h = 0; h < NH; ++h) {
      const Hinge& H = hinges[h];
      const Rot2 Ra = R ? (*R)[H.body_a] : Rot2(q[3 * H.body_a + 2]);
      const Rot2 Rb = R ? (*R)[H.body_b] : Rot2(q[3 * H.body_b + 2]);
      Cq.template block<2, 2>(2 * h, 3 * H.body_a).setIdentity();
      Cq.template block<2, 1>(2 * h, 3 * H.body_a + 2) = Ra.dapply(H.r_a);
      Cq.template block<2, 2>(2 * h, 3 * H.body_b) = -Eigen::Matrix2d::Identity();
      Cq.template block<2, 1>(2 * h, 3 * H.body_b + 2) = -Rb.dapply(H.r_b);
      if (gamma) {
        const double wa = qd[3 * H.body_a + 2], wb = qd[3 * H.body_b + 2];
        gamma->template segment<2>(2 * h) = wa * wa * Ra.apply(H.r_a) - wb * wb * Rb.apply(H.r_b);
      }
    }
  }

  /// Solves the augmented system for accelerations and multipliers. M_blocks[b] is body b's 3x3
  /// (symmetric positive definite) mass matrix. Returns false if a block is singular.
  bool solve(const VecQ& q, const VecQ& qd, const std::array<Mat3, NB>& M_blocks, const VecQ& f,
             VecQ& qdd, VecC& lambda, const std::array<Rot2, NB>* R = nullptr) const {
    MatCQ Cq;
    VecC gamma;
    jacobian(q, qd, Cq, &gamma, R);
    // Minv * [f, Cq^T] body by body, with the closed-form inverse of each symmetric 3x3 block
    // (cofactors; a factorisation with a matrix right-hand side went through Eigen's general
    // triangular-solve path and cost more than the forces).
    VecQ Minv_f;
    Eigen::Matrix<double, NQ, NC> Minv_CqT;
    for (int b = 0; b < NB; ++b) {
      Mat3 Mi;
      if (!inverse_spd3(M_blocks[b], Mi)) return false;
      Minv_f.template segment<3>(3 * b).noalias() = Mi * f.template segment<3>(3 * b);
      Minv_CqT.template block<3, NC>(3 * b, 0).noalias() =
          Mi * Cq.template block<NC, 3>(0, 3 * b).transpose();
    }
    MatCC S;
    S.noalias() = Cq.lazyProduct(Minv_CqT);
    lambda.noalias() = Cq.lazyProduct(Minv_f) - gamma;
    if (!cholesky_solve(S, lambda)) return false;
    qdd = Minv_f;
    qdd.noalias() -= Minv_CqT.lazyProduct(lambda);
    return true;
  }

  /// Inverse of a symmetric positive definite 3x3 matrix by cofactors; false if it is not
  /// positive definite (leading minors) or is ill-conditioned to round-off.
  static bool inverse_spd3(const Mat3& A, Mat3& inv) {
    const double a = A(0, 0), b = A(0, 1), c = A(0, 2), d = A(1, 1), e = A(1, 2), g = A(2, 2);
    const double c00 = d * g - e * e, c01 = c * e - b * g, c02 = b * e - c * d;
    const double det = a * c00 + b * c01 + c * c02;
    const double scale = std::abs(a) * std::abs(d) * std::abs(g);
    if (!(a > 0.0) || !(a * d - b * b > 0.0) || !(det > 1e-14 * scale)) return false;
    const double r = 1.0 / det;
    inv(0, 0) = c00 * r;
    inv(0, 1) = inv(1, 0) = c01 * r;
    inv(0, 2) = inv(2, 0) = c02 * r;
    inv(1, 1) = (a * g - c * c) * r;
    inv(1, 2) = inv(2, 1) = (b * c - a * e) * r;
    inv(2, 2) = (a * d - b * b) * r;
    return true;
  }

  /// Newton projection of positions (eqs. (6)-(9)) with weights W^-1 = diag(inv_mass), then
  /// projection of velocities onto the constraint manifold. Returns the final |C|_inf.
  double project(VecQ& q, VecQ& qd, const VecQ& inv_mass, double tol = 1e-13,
                 int max_iter = 8) const {
    MatCQ Cq;
    Rotations R = rotations(q);
    VecC C = residual(q, R);
    for (int it = 0; it < max_iter && C.cwiseAbs().maxCoeff() > tol; ++it) {
      jacobian(q, qd, Cq, nullptr, &R);
      const Eigen::Matrix<double, NQ, NC> WCt = inv_mass.asDiagonal() * Cq.transpose();
      const MatCC S = Cq * WCt;
      VecC x = C;
      if (!cholesky_solve(S, x)) break;  // singular: leave q, the residual check reports it
      const VecQ dq = -WCt * x;
      q += dq;
      R = rotations(q);
      C = residual(q, R);
      if (dq.cwiseAbs().maxCoeff() < tol) break;
    }
    jacobian(q, qd, Cq, nullptr, &R);
    const Eigen::Matrix<double, NQ, NC> WCt = inv_mass.asDiagonal() * Cq.transpose();
    VecC x = Cq * qd;
    // A singular system leaves the velocities unprojected: report it as an infinite residual so
    // the caller's constraint check stops the run instead of carrying on silently.
    if (!cholesky_solve(Cq * WCt, x)) return std::numeric_limits<double>::infinity();
    qd -= WCt * x;
    return C.cwiseAbs().maxCoeff();
  }
};

}  // namespace wavecat
