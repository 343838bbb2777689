// `wavecat balance`: the towed force balance (design/balance.hpp) over a list of speeds, its
// equilibria, and where the self-propelled forecast from rest lands among them. Registered in
// cli.cpp's run_cli.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/case_options.hpp"
#include "calibration/calibration.hpp"  // parallel_for
#include "design/balance.hpp"
#include "design/sweep.hpp"
#include "io/files.hpp"
#include "sim/model.hpp"
#include "vessel/parameters.hpp"

namespace wavecat::app {

namespace {

struct BalanceOptions {
  double wave_height = std::nan(""), wavelength = std::nan("");
  std::string heading = "head";
  std::string speeds = "0:1.2:0.05";
  int threads = 0;
  std::string out;
  bool json = false;
  std::string theory = "airy";
  double depth = WaveSpec{}.depth;
  double dt = RunOptions{}.dt;
  double duration = RunOptions{}.duration;
  std::string vessel_file, coefficients_file;
  std::vector<std::string> sets;
};

constexpr const char* kCsvHeader =
    "tow_speed_mps,velocity_mean_mps,thrust_total_mean_N,thrust_foil1_mean_N,thrust_foil2_mean_N,"
    "hull_resistance_mean_N,net_force_N,steady,status,message";

std::string g(double x, int digits = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", digits, x + 0.0);  // no "-0.00"
  if (std::string(b).find_first_not_of("-0.") == std::string::npos && b[0] == '-') return b + 1;
  return b;
}

int cmd_balance(const BalanceOptions& o) {
  CaseSpec cs;
  std::string vessel_path, coef_path;
  load_vessel_and_coefficients(o.vessel_file, o.coefficients_file, o.sets, cs.vessel, cs.coef,
                               &vessel_path, &coef_path);
  check_vessel_consistency(cs.vessel);
  set_regular_wave(o.wave_height, o.wavelength, o.heading, cs);
  apply_run_settings(o.depth, o.dt, o.duration, o.theory, cs);
  if (o.threads < 0 || o.threads > 4096)
    throw std::invalid_argument("--threads = " + std::to_string(o.threads) + ": must be in [0, 4096] (0: hardware concurrency)");
  const std::vector<double> speeds = parse_value_list(o.speeds, "--speeds", "[-5, 10] m/s");
  if (!o.out.empty()) resolve_output(o.out, "--out", true, OutputKind::Balance);  // a missing directory, a directory, a read-only file: now
  const RangeCheck range = check_calibration_range(cs, o.coefficients_file);  // a malformed table fails first
  // The sea state and vessel once, before the runs: a wave above the breaking limit is bad input
  // (exit 1), not a curve of failed points.
  (void)build_model(cs.vessel, cs.coef, cs.wave, cs.build);
  const int threads = o.threads;  // parallel_for: 0 = hardware concurrency

  const std::vector<BalancePoint> pts = towed_balance(cs, speeds, threads);
  std::vector<double> v, net;
  // On the measured mean speed of each towed run: the carriage (a stiff damper) lags the set speed
  // by R/K, a few mm/s at 1 m/s and 0.04 m/s at 4 m/s.
  for (const auto& p : pts) {
    v.push_back(p.ok ? p.result.summary.velocity_mean : p.tow_speed);
    net.push_back(p.net_force());
  }
  std::size_t n_failed = 0;
  for (const auto& p : pts) n_failed += !p.ok;
  if (n_failed == pts.size())
    throw std::runtime_error("balance: no towed run finished (at " + format_g(pts.front().tow_speed, 6) +
                             " m/s: " + pts.front().message + ")");
  std::vector<Equilibrium> eq = equilibria_of(v, net);
  // Flag equilibria next to a towed run that did not meet its steady criterion.
  for (auto& e : eq)
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (pts[i].ok && !pts[i].result.summary.steady &&
          ((i + 1 < pts.size() && v[i] <= e.velocity && e.velocity <= v[i + 1]) ||
           (i > 0 && v[i - 1] <= e.velocity && e.velocity <= v[i])))
        e.from_unsteady = true;
  // Each stable equilibrium: let the boat go from its towed state and see where it settles.
  std::vector<Release> released(eq.size());
  parallel_for(static_cast<int>(eq.size()), threads, [&](int i) {
    if (!eq[i].stable) return;
    try {
      released[i].summary = release_from_tow(cs, eq[i].velocity);
      released[i].ok = true;
    } catch (const std::exception& e) {
      released[i].message = e.what();
    }
  });
  // Where the run from rest settles (the forecast), for comparison with the equilibria.
  std::optional<double> vc;
  bool vc_steady = false;  // true only with a forecast (vc set)
  std::string vc_error;
  try {
    const Summary f = forecast(cs).summary;
    vc = f.velocity_mean;
    vc_steady = f.steady;
  } catch (const std::exception& e) {
    vc_error = e.what();
  }
  std::optional<std::size_t> nearest;
  if (vc)
    for (std::size_t i = 0; i < eq.size(); ++i)
      if (!nearest || std::abs(eq[i].velocity - *vc) < std::abs(eq[*nearest].velocity - *vc)) nearest = i;
  // Whether the free boat settles at a stable towed equilibrium (within 3 % of it, or 0.01 m/s).
  std::optional<bool> matches;
  const bool any_stable = std::any_of(eq.begin(), eq.end(), [](const Equilibrium& e) { return e.stable; });
  if (vc_steady && any_stable) {  // an unsettled run is not "away from" anything
    matches = false;
    for (const auto& e : eq)
      if (e.stable && std::abs(e.velocity - *vc) <= std::max(0.03 * std::abs(e.velocity), 0.01)) matches = true;
  }
  // More than one stable free speed: a release settles away from the forecast from rest. Only
  // runs that reached a steady state count: the mean of an unsettled run is no speed the boat
  // holds (a short --duration leaves every run a start-up transient).
  std::vector<double> free_speeds;
  if (vc_steady) free_speeds.push_back(*vc);
  for (const auto& r : released)
    if (r.ok && r.summary.steady) {
      const double x = r.summary.velocity_mean;
      bool seen = false;
      for (const double y : free_speeds) seen = seen || std::abs(x - y) <= std::max(0.03 * std::abs(y), 0.01);
      if (!seen) free_speeds.push_back(x);
    }

  // Everything that decides the curve, for the CSV's first line.
  std::string settings = "H=" + format_g(cs.wave.height, 10) + " m, lambda=" + format_g(cs.wave.wavelength, 10) +
                         " m, heading=" + heading_name(cs.wave.heading) + ", theory=" + o.theory +
                         ", depth=" + format_g(cs.wave.depth, 10) + " m, dt=" + format_g(cs.run.dt, 6) +
                         " s, duration=" + format_g(cs.run.duration, 6) + " s, vessel " + vessel_path +
                         ", coefficients " + coef_path;
  for (const auto& a : o.sets) settings += ", --set " + a;
  if (!o.out.empty()) {
    std::string text = "# wavecat balance: " + settings + "\n" + kCsvHeader + "\n";
    for (const auto& p : pts) {
      const Summary& s = p.result.summary;
      text += format_value(p.tow_speed);
      for (const double x : {s.velocity_mean, s.thrust_total_mean, s.thrust_mean[0], s.thrust_mean[1],
                             s.hull_resistance_mean, p.net_force()}) {
        text += ',';
        if (p.ok) text += format_value(x);
      }
      text += ',';
      if (p.ok) text += s.steady ? "1" : "0";
      text += p.ok ? ",ok," : ",failed,";
      text += csv_quote(p.message);
      text += '\n';
    }
    // The equilibria as trailing comment lines, so tools/plot marks the ones found here rather
    // than recomputing them with rules of its own.
    for (std::size_t i = 0; i < eq.size(); ++i) {
      const auto& e = eq[i];
      text += "# equilibrium " + format_value(e.velocity) + " m/s " + (e.stable ? "stable" : "unstable") +
              " slope " + format_value(e.slope) + " N s/m" + (e.from_unsteady ? " beside-unsteady" : "");
      if (released[i].ok) text += " released-to " + format_value(released[i].summary.velocity_mean) + " m/s";
      text += "\n";
    }
    write_file_atomically(o.out, text, "--out");
  }

  if (o.json) {
    nlohmann::ordered_json j;
    j["wave_height_m"] = cs.wave.height;
    j["wavelength_m"] = cs.wave.wavelength;
    j["heading"] = heading_name(cs.wave.heading);
    j["settings"] = settings;
    nlohmann::ordered_json arr = nlohmann::ordered_json::array();
    for (const auto& p : pts) {
      const Summary& s = p.result.summary;
      nlohmann::ordered_json e;
      e["tow_speed_mps"] = p.tow_speed;
      // A failed point has every key, null, as a sweep's failed row has every column (review).
      auto value = [&](auto x) { return p.ok ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); };
      e["velocity_mean_mps"] = value(s.velocity_mean);
      e["thrust_total_mean_N"] = value(s.thrust_total_mean);
      e["thrust_foil1_mean_N"] = value(s.thrust_mean[0]);
      e["thrust_foil2_mean_N"] = value(s.thrust_mean[1]);
      e["hull_resistance_mean_N"] = value(s.hull_resistance_mean);
      e["net_force_N"] = value(p.net_force());
      e["steady"] = value(s.steady);
      e["status"] = p.ok ? "ok" : "failed";
      e["message"] = p.message;
      arr.push_back(e);
    }
    j["points"] = arr;
    nlohmann::ordered_json ej = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < eq.size(); ++i) {
      const auto& e = eq[i];
      const auto& r = released[i];
      ej.push_back({{"velocity_mps", e.velocity}, {"stable", e.stable}, {"slope_N_s_per_m", e.slope},
                    {"from_unsteady_points", e.from_unsteady},
                    {"released_velocity_mps", r.ok ? nlohmann::ordered_json(r.summary.velocity_mean) : nlohmann::ordered_json(nullptr)},
                    {"released_steady", r.ok ? nlohmann::ordered_json(r.summary.steady) : nlohmann::ordered_json(nullptr)},
                    {"released_error", r.message.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.message)}});
    }
    j["equilibria"] = ej;
    j["stable_equilibria"] = static_cast<int>(std::count_if(eq.begin(), eq.end(), [](const Equilibrium& e) { return e.stable; }));
    j["forecast_velocity_mps"] = vc ? nlohmann::ordered_json(*vc) : nlohmann::ordered_json(nullptr);
    j["forecast_error"] = vc ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(vc_error);
    j["forecast_steady"] = vc ? nlohmann::ordered_json(vc_steady) : nlohmann::ordered_json(nullptr);
    j["forecast_at_stable_equilibrium"] = matches ? nlohmann::ordered_json(*matches) : nlohmann::ordered_json(nullptr);
    j["stable_free_speeds_mps"] = free_speeds;
    add_range_json(j, range);
    j["out"] = o.out.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.out);
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  std::printf("wavecat balance: H = %s m, lambda = %s m, %s seas; hull towed at %zu speed%s (%s to %s m/s)\n",
              format_g(cs.wave.height, 6).c_str(), format_g(cs.wave.wavelength, 6).c_str(),
              heading_name(cs.wave.heading), speeds.size(), speeds.size() == 1 ? "" : "s",
              format_g(speeds.front(), 6).c_str(),
              format_g(speeds.back(), 6).c_str());
  std::printf("  %9s %11s %11s %11s %11s %11s\n", "V (m/s)", "T_S (N)", "R_hull (N)", "net (N)", "T1 (N)", "T2 (N)");
  for (const auto& p : pts) {
    const Summary& s = p.result.summary;
    if (p.ok)
      std::printf("  %9s %11s %11s %11s %11s %11s%s\n", g(p.tow_speed, 3).c_str(), g(s.thrust_total_mean, 2).c_str(),
                  g(s.hull_resistance_mean, 2).c_str(), g(p.net_force(), 2).c_str(), g(s.thrust_mean[0], 2).c_str(),
                  g(s.thrust_mean[1], 2).c_str(), s.steady ? "" : "  (not steady)");
    else
      std::printf("  %9s   failed: %s\n", g(p.tow_speed, 3).c_str(), p.message.c_str());
  }
  std::printf("  V = the carriage's tow speed; T1, T2 = bow and stern foil pairs; net = T_S - R_hull, + pushes the boat forward\n");
  if (eq.empty()) {
    const std::size_t n_run = speeds.size() - static_cast<std::size_t>(n_failed);
    const std::string failed = n_failed ? "; " + std::to_string(n_failed) + " of " + std::to_string(speeds.size()) +
                                              " towed runs failed" : "";
    if (n_run < 2)
      std::printf("  equilibria: none found in %s to %s m/s (fewer than two towed runs succeeded%s)\n",
                  format_g(speeds.front(), 6).c_str(), format_g(speeds.back(), 6).c_str(), failed.c_str());
    else
      std::printf("  equilibria: none in %s to %s m/s (the net force keeps one sign over the runs that succeeded%s)\n",
                  format_g(speeds.front(), 6).c_str(), format_g(speeds.back(), 6).c_str(), failed.c_str());
  } else {
    for (std::size_t i = 0; i < eq.size(); ++i) {
      const auto& e = eq[i];
      std::printf("  equilibrium %s m/s, %s (d net/dV = %s N s/m)%s\n", g(e.velocity, 3).c_str(),
                  e.stable ? "stable" : "unstable", g(e.slope, 1).c_str(),
                  e.from_unsteady ? "  (beside a towed run that was not steady)" : "");
      if (released[i].ok)
        std::printf("      let go from the towed state there, the free boat settles at %s m/s%s\n",
                    g(released[i].summary.velocity_mean, 4).c_str(), released[i].summary.steady ? "" : " (not steady)");
      else if (e.stable)
        std::printf("      let go from the towed state there: %s\n", released[i].message.c_str());
    }
  }
  if (vc)
    std::printf("  self-propelled forecast from rest: V_C = %s m/s%s%s\n", g(*vc, 4).c_str(),
                vc_steady ? "" : " (not steady: the mean of the last periods; try a longer --duration)",
                nearest ? (", nearest equilibrium " + g(eq[*nearest].velocity, 3) + " m/s").c_str() : "");
  else
    std::printf("  self-propelled forecast from rest failed: %s\n", vc_error.c_str());
  if (free_speeds.size() > 1) {
    std::string list;
    for (const double x : free_speeds) list += (list.empty() ? "" : ", ") + g(x, 3);
    std::printf("  note: the free boat has %zu stable speeds here (%s m/s%s): the start-up\n"
                "        decides which one it sails at\n", free_speeds.size(), list.c_str(),
                vc_steady ? "; the first from rest" : "");
  } else if (matches && !*matches) {
    std::printf("  note: the free boat from rest settles away from every stable towed equilibrium: at its\n"
                "        speed its mean forces differ from the towed runs' (each starts from rest at its speed)\n");
  }
  if (range.inside)
    std::printf("  calibration range %s\n", *range.inside ? ("inside (" + range.note + ")").c_str()
                                                        : ("OUTSIDE: " + range.note + ": coefficients extrapolated").c_str());
  if (!o.out.empty()) std::printf("  written to %s\n", o.out.c_str());
  return 0;
}

}  // namespace

CLI::App* add_balance_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<BalanceOptions>();
  auto* c = app.add_subcommand(
      "balance",
      "towed force balance: mean foil thrust and hull resistance with the hull held at each of a list of speeds, and the speeds where they balance");
  c->footer(
      "Each speed is a towing-tank run (as forecast --tow-speed). Equilibria are the speeds where\n"
      "T_S - R_hull changes sign (linear between the runs' measured mean speeds): stable where it falls with\n"
      "speed. The free boat can hold more than one stable speed (each stable equilibrium is also\n"
      "tried free, below); the start-up decides which one it reaches (README, `balance`).\n"
      "CSV (--out): '# wavecat balance: ...' line, then " + std::string(kCsvHeader) + ",\n"
      "then one '# equilibrium V m/s stable|unstable slope S N s/m [released-to V m/s]' line per\n"
      "equilibrium. Each stable one is also tried free: towed there for 80 s, then let go.");
  c->add_option("--wave-height", o->wave_height, "regular wave height H (crest to trough), m")->required();
  c->add_option("--wavelength", o->wavelength, "wavelength lambda, m")->required();
  c->add_option("--heading", o->heading, "head | following");
  c->add_option("--speeds", o->speeds, "towed speeds, m/s: V1,V2,... | START:STOP:STEP, increasing, each in [-5, 10]")->capture_default_str();
  c->add_option("--threads", o->threads, "worker threads (default: hardware concurrency)");
  c->add_option("--out", o->out, "also write the curve as CSV");
  c->add_flag("--json", o->json, "print one JSON object instead of the table");
  add_run_setting_options(c, o->theory, o->depth, o->dt, o->duration, "longest simulated time per speed, s");
  add_vessel_options(c, o->vessel_file, o->coefficients_file, o->sets);
  run = [o] { return cmd_balance(*o); };
  return c;
}

}  // namespace wavecat::app
