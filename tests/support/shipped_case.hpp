#pragma once
// The case `wavecat forecast` runs by default: the bundled vessel with the shipped calibration
// (calibration/coefficients.toml), at a regular head-sea wave of height H and length L (m).
#include "sim/forecast.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat_test {

inline wavecat::CaseSpec shipped_case(double H, double L) {
  wavecat::CaseSpec cs;
  wavecat::load_parameter_file(wavecat::default_vessel_path(), false, cs.vessel, cs.coef);
  wavecat::load_parameter_file(wavecat::default_coefficients_path(), true, cs.vessel, cs.coef);
  cs.wave.height = H;
  cs.wave.wavelength = L;
  return cs;
}

}  // namespace wavecat_test
