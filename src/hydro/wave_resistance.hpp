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

/// The speed grid, m/s: uniform steps in three segments, fine where Michell's interference humps
/// are close together. Their spacing in speed grows as U^3 (the bow-stern phase is g L / U^2):
/// for the 4 m hull ~0.05 m/s apart at 0.8 m/s, ~0.15 m/s at 1.2 m/s, broad beyond Fn = 0.35.
/// Up to session 16 the grid was 0.1 m/s throughout, and linear interpolation cut across the
/// humps below 2 m/s: R_W of both demihulls 0.17 N low at 0.85 m/s, 0.48 N (half) at 0.95 m/s,
/// 1.1-1.3 N near 1.15 m/s (low) and 1.35 m/s (high), against a 0.002 m/s grid; with this one (219
/// speeds instead of 58) at most 0.04 N per demihull below 2.2 m/s and 0.07 N of ~60 N on the
/// last hump (tests/test_wave_resistance.cpp), for a few milliseconds more per hull geometry
/// (tables are cached).
struct SpeedGridSegment {
  double u_start, du;  ///< m/s
  int intervals;
};
inline constexpr SpeedGridSegment kWaveResistanceGrid[3] = {{0.3, 0.01, 70}, {1.0, 0.02, 80}, {2.6, 0.05, 68}};

struct WaveResistanceTable {
  std::vector<double> cw;      ///< wave-making coefficient on the wetted surface at speed(i), -
  double wetted_surface = 0;   ///< m^2 of one demihull
  /// R_W of one demihull at speed u (m/s), N (sign follows u).
  double resistance(double u, double rho) const;
  /// The grid speed of cw[i], m/s (kWaveResistanceGrid; the last is 6 m/s).
  static double speed(int i);
  static int size();  ///< number of grid speeds
};

/// Builds (or returns from a process-wide cache) the table for a demihull of length L, beam B,
/// draft T, waterline exponent p and section exponent n, with wetted surface S (m^2). The cache
/// holds at most 256 tables (an optimiser varying the hull would otherwise grow it without
/// bound); it is cleared when full, and models keep their own tables alive through the pointer.
std::shared_ptr<const WaveResistanceTable> michell_table(double L, double B, double T, double p,
                                                         double n, double S, double g);

}  // namespace wavecat
