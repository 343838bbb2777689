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
// so it costs three closed-form 3x3 inversions and one (2 NH)x(2 NH) block LDL^T.
//
// Hinge h joins point r_a (body frame of body a) to point r_b (body frame of body b):
//     C_h(q) = p_a(q_a) - p_b(q_b) = 0   (2 equations).
// lambda_h (earth frame, N) is then the force exerted by body a on body b at the hinge.
#include <Eigen/Core>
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
  VecC residual(const VecQ& q) const { return residual(q, hinge_ends(rotations(q))); }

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

  /// One end of a hinge: its body, the sign of its block in C_q (+1 body a, -1 body b), the
  /// hinge point's dp/dtheta = R' r (dx, dz) and R r (arm), m, in the earth frame.
  /// No default member values: hinge_ends sets every field, and value-initialised Ends were a
  /// `rep stos` on every right-hand side.
  struct End {
    int body;
    double sign, dx, dz, arm_x, arm_z;
  };
  using Ends = std::array<std::array<End, 2>, NH>;
  Ends hinge_ends(const Rotations& R) const {
    Ends ends;
    for (int h = 0; h < NH; ++h) {
      const Hinge& H = hinges[h];
      for (int e = 0; e < 2; ++e) {
        const int b = e == 0 ? H.body_a : H.body_b;
        const Vec2& r = e == 0 ? H.r_a : H.r_b;
        const Rot2& Rb = R[b];
        End& E = ends[h][e];
        E.body = b;
        E.sign = e == 0 ? 1.0 : -1.0;
        E.arm_x = Rb.c * r[0] + Rb.s * r[1];   // Rot2::apply
        E.arm_z = -Rb.s * r[0] + Rb.c * r[1];
        E.dx = E.arm_z;                        // Rot2::dapply = (Rr_z, -Rr_x)
        E.dz = -E.arm_x;
      }
    }
    return ends;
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
    const Rotations Rq = R ? *R : rotations(q);
    // Body by body, with the closed-form inverse Mi of each symmetric 3x3 block (cofactors):
    // Minv f, and G_he = Mi_b C_he^T for each hinge end e on body b. C_q is never formed: the
    // row pair of hinge h has [s I, s d] on each of its two bodies (s = +1 on body a, -1 on b;
    // d = dp/dtheta of the hinge point), so every product is a few scalar lines. Scalars, not
    // Eigen 2- and 3-vectors: those went through memory as halves and were reloaded as packed
    // vectors (a store-forwarding stall), and C_q is two-thirds zeros.
    double Mi[NB][3][3], Mf[NB][3];
    for (int b = 0; b < NB; ++b) {
      if (!inverse_spd3(M_blocks[b], Mi[b])) return false;
      for (int r = 0; r < 3; ++r)
        Mf[b][r] = Mi[b][r][0] * f[3 * b] + Mi[b][r][1] * f[3 * b + 1] + Mi[b][r][2] * f[3 * b + 2];
    }
    Ends ends = hinge_ends(Rq);
    double G[NH][2][3][2];  // G[h][e] = Mi_b C_he^T, 3x2
    for (int h = 0; h < NH; ++h)
      for (int e = 0; e < 2; ++e) {
        const End& E = ends[h][e];
        const double(*M)[3] = Mi[E.body];
        for (int r = 0; r < 3; ++r) {
          G[h][e][r][0] = E.sign * (M[r][0] + E.dx * M[r][2]);
          G[h][e][r][1] = E.sign * (M[r][1] + E.dz * M[r][2]);
        }
      }
    // S = C_q Minv C_q^T (hinges share the hull, so the off-diagonal blocks come from it) and
    // the right-hand side C_q Minv f - gamma, gamma = -(C_q q')_q q' = w_a^2 R_a r_a - w_b^2 R_b r_b.
    // Each 2x2 block of S is summed in registers and stored once: a zero-filled S (Eigen's
    // setZero became a `rep stos`) was read back before its stores had retired.
    MatCC S;
    for (int h = 0; h < NH; ++h) {
      for (int e = 0; e < 2; ++e) {
        const End& E = ends[h][e];
        const double w = qd[3 * E.body + 2];
        const double* m = Mf[E.body];
        lambda[2 * h] = (e == 0 ? 0.0 : lambda[2 * h]) + E.sign * (m[0] + E.dx * m[2]) -
                        E.sign * w * w * E.arm_x;
        lambda[2 * h + 1] = (e == 0 ? 0.0 : lambda[2 * h + 1]) + E.sign * (m[1] + E.dz * m[2]) -
                            E.sign * w * w * E.arm_z;
      }
      for (int k = 0; k < NH; ++k) {
        double blk[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
        for (int e = 0; e < 2; ++e) {
          const End& E = ends[h][e];
          for (int e2 = 0; e2 < 2; ++e2) {
            if (ends[k][e2].body != E.body) continue;
            const double(*g)[2] = G[k][e2];
            for (int j = 0; j < 2; ++j) {
              blk[0][j] += E.sign * (g[0][j] + E.dx * g[2][j]);
              blk[1][j] += E.sign * (g[1][j] + E.dz * g[2][j]);
            }
          }
        }
        for (int r = 0; r < 2; ++r)
          for (int j = 0; j < 2; ++j) S(2 * h + r, 2 * k + j) = blk[r][j];
      }
    }
    if (!cholesky_solve(S, lambda)) return false;
    double a[NB][3];
    for (int b = 0; b < NB; ++b)
      for (int r = 0; r < 3; ++r) a[b][r] = Mf[b][r];
    for (int h = 0; h < NH; ++h)
      for (int e = 0; e < 2; ++e) {
        const int b = ends[h][e].body;
        for (int r = 0; r < 3; ++r)
          a[b][r] -= G[h][e][r][0] * lambda[2 * h] + G[h][e][r][1] * lambda[2 * h + 1];
      }
    for (int b = 0; b < NB; ++b)
      for (int r = 0; r < 3; ++r) qdd[3 * b + r] = a[b][r];
    return true;
  }

  /// Inverse of a symmetric positive definite 3x3 matrix by cofactors; false if it is not
  /// positive definite (leading minors) or is ill-conditioned to round-off.
  static bool inverse_spd3(const Mat3& A, double (&inv)[3][3]) {
    const double a = A(0, 0), b = A(0, 1), c = A(0, 2), d = A(1, 1), e = A(1, 2), g = A(2, 2);
    const double c00 = d * g - e * e, c01 = c * e - b * g, c02 = b * e - c * d;
    const double det = a * c00 + b * c01 + c * c02;
    const double scale = std::abs(a) * std::abs(d) * std::abs(g);
    if (!(a > 0.0) || !(a * d - b * b > 0.0) || !(det > 1e-14 * scale)) return false;
    const double r = 1.0 / det;
    inv[0][0] = c00 * r;
    inv[0][1] = inv[1][0] = c01 * r;
    inv[0][2] = inv[2][0] = c02 * r;
    inv[1][1] = (a * g - c * c) * r;
    inv[1][2] = inv[2][1] = (b * c - a * e) * r;
    inv[2][2] = (a * d - b * b) * r;
    return true;
  }

  /// Newton projection of positions (eqs. (6)-(9)) with weights W^-1 = diag(inv_mass), then
  /// projection of velocities onto the constraint manifold. Returns the final |C|_inf.
  double project(VecQ& q, VecQ& qd, const VecQ& inv_mass, double tol = 1e-13,
                 int max_iter = 8) const {
    // The products with C_q and W C_q^T (W = diag(inv_mass)) from the hinge ends, as in solve;
    // one set of ends per configuration gives the residual, the Newton step and, at the end,
    // the velocity projection.
    Ends ends = hinge_ends(rotations(q));
    VecC C = residual(q, ends);
    for (int it = 0; it < max_iter && C.cwiseAbs().maxCoeff() > tol; ++it) {
      VecC x = C;
      if (!cholesky_solve(weighted_schur(ends, inv_mass), x)) break;  // singular: leave q, the
                                                                       // residual check reports it
      VecQ dq = VecQ::Zero();
      add_weighted_transpose(ends, inv_mass, x, -1.0, dq);
      q += dq;
      ends = hinge_ends(rotations(q));
      C = residual(q, ends);
      if (dq.cwiseAbs().maxCoeff() < tol) break;
    }
    VecC x;
    for (int h = 0; h < NH; ++h) {  // C_q q'
      x[2 * h] = x[2 * h + 1] = 0.0;
      for (int e = 0; e < 2; ++e) {
        const End& E = ends[h][e];
        const int o = 3 * E.body;
        x[2 * h] += E.sign * (qd[o] + E.dx * qd[o + 2]);
        x[2 * h + 1] += E.sign * (qd[o + 1] + E.dz * qd[o + 2]);
      }
    }
    // A singular system leaves the velocities unprojected: report it as an infinite residual so
    // the caller's constraint check stops the run instead of carrying on silently.
    if (!cholesky_solve(weighted_schur(ends, inv_mass), x))
      return std::numeric_limits<double>::infinity();
    add_weighted_transpose(ends, inv_mass, x, -1.0, qd);
    return C.cwiseAbs().maxCoeff();
  }

 private:
  /// C(q) from the hinge ends at q: the sum over both ends of sign (position + R r), m.
  static VecC residual(const VecQ& q, const Ends& ends) {
    VecC C;
    for (int h = 0; h < NH; ++h) {
      const End &A = ends[h][0], &B = ends[h][1];  // body a (sign +1), body b (sign -1)
      C[2 * h] = (q[3 * A.body] + A.arm_x) - (q[3 * B.body] + B.arm_x);
      C[2 * h + 1] = (q[3 * A.body + 1] + A.arm_z) - (q[3 * B.body + 1] + B.arm_z);
    }
    return C;
  }
  /// S = C_q W C_q^T for W = diag(w): hinge blocks
  /// S_hk = sum over shared bodies of s_h s_k [w0 + w2 dx_h dx_k, w2 dx_h dz_k; w2 dz_h dx_k, w1 + w2 dz_h dz_k].
  static MatCC weighted_schur(const Ends& ends, const VecQ& w) {
    MatCC S;  // block by block in registers (see solve)
    for (int h = 0; h < NH; ++h)
      for (int k = 0; k < NH; ++k) {
        double s00 = 0.0, s01 = 0.0, s10 = 0.0, s11 = 0.0;
        for (int e = 0; e < 2; ++e)
          for (int e2 = 0; e2 < 2; ++e2) {
            const End &A = ends[h][e], &B = ends[k][e2];
            if (A.body != B.body) continue;
            const int o = 3 * A.body;
            const double ss = A.sign * B.sign, w2 = w[o + 2];
            s00 += ss * (w[o] + w2 * A.dx * B.dx);
            s01 += ss * (w2 * A.dx * B.dz);
            s10 += ss * (w2 * A.dz * B.dx);
            s11 += ss * (w[o + 1] + w2 * A.dz * B.dz);
          }
        S(2 * h, 2 * k) = s00;
        S(2 * h, 2 * k + 1) = s01;
        S(2 * h + 1, 2 * k) = s10;
        S(2 * h + 1, 2 * k + 1) = s11;
      }
    return S;
  }
  /// v += a W C_q^T x.
  static void add_weighted_transpose(const Ends& ends, const VecQ& w, const VecC& x, double a,
                                     VecQ& v) {
    for (int h = 0; h < NH; ++h)
      for (int e = 0; e < 2; ++e) {
        const End& E = ends[h][e];
        const int o = 3 * E.body;
        const double sx0 = a * E.sign * x[2 * h], sx1 = a * E.sign * x[2 * h + 1];
        v[o] += w[o] * sx0;
        v[o + 1] += w[o + 1] * sx1;
        v[o + 2] += w[o + 2] * (E.dx * sx0 + E.dz * sx1);
      }
  }
};

}  // namespace wavecat
