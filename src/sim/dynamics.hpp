#pragma once
// The right-hand side: generalized forces and configuration-dependent mass matrix of the hull and
// the two foil pairs, and the constrained solve for accelerations and hinge forces. Allocation
// free; one call costs a few microseconds.
#include "sim/model.hpp"
#include "sim/state.hpp"

namespace wavecat {

/// The towing carriage of towed runs (Switches::tow_speed): a speed spring on the hull's surge,
/// F = -K (u - U_tow) with K = kCarriageRate x (hull mass + surge added mass), 1/s. Stiff enough
/// that the boat lags the set speed by < 1 mm/s at the paper's speeds; its decay rate is a real
/// eigenvalue of -30 /s, which RK4 integrates stably only for rate x step < 2.79, so the
/// simulator splits steps longer than kCarriageRateStep / kCarriageRate (sim/simulator.cpp).
constexpr double kCarriageRate = 30.0;
constexpr double kCarriageRateStep = 2.0;

/// Wave ramp factor at time t (0 at t = 0, 1 after model.ramp_time, C1-smooth in between).
double wave_ramp(const Model& m, double t);

/// Computes q'' and the hinge multipliers at state s. Fills `out` when non-null. Returns false
/// if the constrained system is singular (a diverged state).
/// aero_rate (optional) receives the time derivative of s.aero (unsteady foil lift states).
bool evaluate(const Model& m, const State& s, Vec9& qdd, Vec4& lambda, Outputs* out = nullptr,
              VecAero* aero_rate = nullptr);

/// Builds a consistent state from minimal coordinates: hull CG (x, z, theta) and hinge angles.
State assemble_state(const Model& m, double x, double z, double theta, double phi1, double phi2);

}  // namespace wavecat
