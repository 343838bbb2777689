#pragma once
// Calm-water wave-making resistance of one demihull by Michell's thin-ship integral (Michell
// 1898; in the form of Tuck 1989, J. Eng. Math. 23:29-44):
//   R_W = (4 rho g^2 / (pi U^2)) int_1^inf (P^2 + Q^2) lambda^2 / sqrt(lambda^2 - 1) dlambda,
//   P + iQ = int int dY/dx exp(k0 lambda^2 z + i k0 lambda x) dx dz,   k0 = g / U^2,
// with Y(x, z) the half-breadth of the generalised Wigley hull of hull.hpp. The hull form is
// separable, so the double integral is a product of two single ones. Tabulated once per hull
// geometry (cached) as C_W(U) = R_W / (1/2 rho U^2 S) and interpolated.
#include <memory>
#include <vector>

namespace wavecat {

struct WaveResistanceTable {
  double u0 = 0.3, du = 0.1;   ///< speed grid, m/s (Delta Fn = 0.016 for the 4 m hull)
  std::vector<double> cw;      ///< wave-making coefficient on the wetted surface, -
  double wetted_surface = 0;   ///< m^2 of one demihull
  /// R_W of one demihull at speed u (m/s), N (sign follows u).
  double resistance(double u, double rho) const;
};

/// Builds (or returns from a process-wide cache) the table for a demihull of length L, beam B,
/// draft T, waterline exponent p and section exponent n, with wetted surface S (m^2). The cache
/// holds at most 256 tables (an optimiser varying the hull would otherwise grow it without
/// bound); it is cleared when full, and models keep their own tables alive through the pointer.
std::shared_ptr<const WaveResistanceTable> michell_table(double L, double B, double T, double p,
                                                         double n, double S, double g);

}  // namespace wavecat
