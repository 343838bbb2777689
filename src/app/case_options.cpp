#include "app/case_options.hpp"
#include "io/files.hpp"

#include <iostream>
#include <map>
#include <set>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "calibration/uncertainty.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat::app {

std::optional<std::string> coefficients_file_in_use(const std::string& option) {
  // "none": the built-in physical defaults of `wavecat params`, the uncalibrated model (a file
  // of that name is ./none).
  if (option == kNoCoefficientsFile) return std::nullopt;
  if (!option.empty()) return option;
  const std::string d = default_coefficients_path();
  if (std::filesystem::exists(d)) return d;
  return std::nullopt;
}

std::optional<CalibrationEnvelope> coefficients_envelope(const std::string& coefficients_file) {
  const std::optional<std::string> cf = coefficients_file_in_use(coefficients_file);
  if (!cf) return std::nullopt;
  return load_calibration_envelope(*cf);  // malformed table: an error
}

RangeCheck check_calibration_range(const CaseSpec& cs, const std::string& coefficients_file) {
  RangeCheck rc;
  const auto env = coefficients_envelope(coefficients_file);
  if (!env) return rc;
  rc.inside = outside_envelope(*env, cs.wave.height, cs.wave.wavelength, cs.wave.heading).empty();
  rc.note = calibration_range_note(*env, cs.wave.height, cs.wave.wavelength, cs.wave.heading);
  return rc;
}

void add_range_json(nlohmann::ordered_json& j, const RangeCheck& rc) {
  j["in_calibration_range"] = rc.inside ? nlohmann::ordered_json(*rc.inside) : nlohmann::ordered_json(nullptr);
  j["calibration_range_note"] = rc.inside ? nlohmann::ordered_json(rc.note) : nlohmann::ordered_json(nullptr);
}

void add_run_setting_options(CLI::App* c, std::string& theory, double& depth, double& dt, double& duration,
                             const std::string& duration_help) {
  c->add_option("--wave-theory", theory, "airy | stokes5 (Fenton 1985 fifth order)");
  c->add_option("--depth", depth, "water depth, m")->capture_default_str();
  c->add_option("--dt", dt, "time step, s")->capture_default_str();
  c->add_option("--duration", duration, duration_help)->capture_default_str();
}

void warn(const std::string& message) {
  std::cout.flush();  // after what the command has printed so far
  std::cerr << message << "\n";
}

void load_parameter_file_warned(const std::string& path, bool coefficients_file, Vessel& v,
                                Coefficients& c, const std::set<std::string>& given) {
  std::vector<std::string> unset;
  load_parameter_file(path, coefficients_file, v, c, &unset);
  std::erase_if(unset, [&](const std::string& name) { return given.count(name) > 0; });
  if (!unset.empty()) warn(partial_file_warning(path, coefficients_file, unset));
}

void load_vessel_and_coefficients(const std::string& vessel_file, const std::string& coef_file,
                                  const std::vector<std::string>& sets, Vessel& v, Coefficients& c,
                                  std::string* vessel_path, std::string* coef_path) {
  // A parameter set twice is a mistake to report, not a silent "last one wins".
  std::map<std::string, std::string> given;
  for (const auto& s : sets) {
    const std::string name = assignment_name(s);
    if (const auto [it, fresh] = given.emplace(name, s); !fresh)
      throw std::invalid_argument("--set " + name + ": given twice (" + it->second + ", " + s + ")");
  }
  std::set<std::string> given_names;
  for (const auto& g : given) given_names.insert(g.first);
  const std::string vp = vessel_file.empty() ? default_vessel_path() : vessel_file;
  // A file the user named is named with its option in the error ("--vessel none: file not found").
  if (!vessel_file.empty()) require_regular_file(vessel_file, "--vessel");
  if (!coef_file.empty() && coef_file != kNoCoefficientsFile) require_regular_file(coef_file, "--coefficients");
  load_parameter_file_warned(vp, false, v, c, given_names);
  const std::optional<std::string> cf = coefficients_file_in_use(coef_file);
  if (cf) {
    // Its [sigma], [correlation] and [fit] tables too, whether or not this command draws the
    // band from them: a file is valid or not, not valid with --no-band only. First, so a bad
    // table is the one line printed (not after the partial-file warning).
    load_coefficient_covariance(*cf);
    load_parameter_file_warned(*cf, true, v, c, given_names);
  }
  const std::string cp = cf ? *cf : "(built-in)";
  for (const auto& s : sets) apply_assignment(s, v, c);
  if (vessel_path) *vessel_path = vp;
  if (coef_path) *coef_path = cp;
}

void add_vessel_options(CLI::App* c, std::string& vessel_file, std::string& coefficients_file,
                        std::vector<std::string>& sets) {
  c->add_option("--vessel", vessel_file, "vessel file (TOML); default data/vessels/wave-controller.toml");
  c->add_option("--coefficients", coefficients_file, "model coefficients file (TOML); default calibration/coefficients.toml; none = the uncalibrated built-in defaults");
  c->add_option("--set", sets, "override a parameter, NAME=VALUE in the unit `wavecat params` lists (repeatable)");
}

void set_regular_wave(double H, double L, const std::string& heading, CaseSpec& cs) {
  if (!std::isfinite(H) || H < 0.0)
    throw std::invalid_argument("--wave-height = " + format_shortest(H) + ": must be a finite number >= 0 m (0 = still water)");
  if (!std::isfinite(L) || L < 0.5 || L > 1000.0)
    throw std::invalid_argument("--wavelength = " + format_shortest(L) + ": must be in [0.5, 1000] m");
  cs.wave.height = H + 0.0;  // -0 is 0 (it was echoed as "H = -0 m")
  cs.wave.wavelength = L;
  if (heading == "head") cs.wave.heading = Heading::Head;
  else if (heading == "following") cs.wave.heading = Heading::Following;
  else throw std::invalid_argument("--heading = " + heading + ": must be head or following");
}

void apply_run_settings(double depth, double dt, double duration, const std::string& theory,
                        CaseSpec& cs) {
  auto bad = [](const std::string& m) { throw std::invalid_argument(m); };
  if (!std::isfinite(depth) || depth < 0.5 || depth > 10000.0)
    bad("--depth = " + format_g(depth) + ": must be in [0.5, 10000] m");
  if (!std::isfinite(dt) || dt < kMinTimeStep || dt > kMaxTimeStep)
    bad("--dt = " + format_g(dt) + ": must be in [" + format_g(kMinTimeStep) + ", " +
        format_g(kMaxTimeStep) + "] s");
  if (!std::isfinite(duration) || duration <= 0.0 || duration > 1e5)
    bad("--duration = " + format_g(duration) + ": must be in (0, 100000] s");
  if (duration / dt > kMaxSteps)
    bad("--duration / --dt = " + format_g(duration / dt) +
        " steps: at most " + format_g(kMaxSteps) + " per run (a longer --dt or a shorter --duration)");
  cs.wave.depth = depth;
  if (theory == "airy") cs.wave.theory = WaveTheory::Airy;
  else if (theory == "stokes5") cs.wave.theory = WaveTheory::Stokes5;
  else bad("--wave-theory = " + theory + ": must be airy or stokes5");
  cs.run.dt = dt;
  cs.run.duration = duration;
}

nlohmann::ordered_json result_json(const ForecastResult& r) {
  nlohmann::ordered_json j;
  for (const auto& [k, v] : result_fields(r)) {
    if (k == "steady") j[k] = v != 0.0;
    else if (std::isnan(v)) j[k] = nullptr;
    else if (k == "steps" || k == "rhs_evaluations") j[k] = static_cast<long>(v);
    else j[k] = v;
  }
  return j;
}

}  // namespace wavecat::app
