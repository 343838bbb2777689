#include "calibration/envelope.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <toml++/toml.h>

#include "io/files.hpp"
#include "io/format.hpp"

namespace wavecat {

namespace {

[[noreturn]] void fail(const std::string& path, const toml::source_region& r, const std::string& m) {
  throw std::runtime_error(toml_where(path, r) + ": [envelope] " + m);
}

/// 6 significant digits in messages (0.30000000000000004 -> 0.3), 17 (round trip) in the file.
std::string g6(double x) { return format_g(x, 6); }
std::string g17(double x) { return format_g(x, 17); }


void read_range(const std::string& path, const toml::table& t, const toml::source_region& table_src,
                const char* key, const char* unit, double& lo, double& hi) {
  const toml::node* n = t.get(key);
  if (!n) fail(path, table_src, std::string(key) + ": missing (a [min, max] pair in " + unit + ")");
  const toml::array* a = n->as_array();
  auto number = [](const toml::node& v) -> std::optional<double> {
    if (auto d = v.value_exact<double>()) return *d;
    if (auto i = v.value_exact<int64_t>()) return static_cast<double>(*i);
    return std::nullopt;
  };
  std::optional<double> x0, x1;
  if (a && a->size() == 2) {
    x0 = number(*a->get(0));
    x1 = number(*a->get(1));
  }
  if (!x0 || !x1 || !std::isfinite(*x0) || !std::isfinite(*x1) || !(*x0 > 0) || !(*x1 >= *x0))
    fail(path, n->source(), std::string(key) + " must be a [min, max] pair of numbers in " + unit +
                                " with 0 < min <= max");
  lo = *x0;
  hi = *x1;
}

}  // namespace

std::optional<CalibrationEnvelope> load_calibration_envelope(const std::string& path) {
  const toml::table tbl = parse_toml_file(path);
  const toml::node* node = tbl.get("envelope");
  if (!node) return std::nullopt;
  const toml::table* t = node->as_table();
  if (!t) throw std::runtime_error(toml_where(path, node->source()) + ": envelope must be a [table]");
  for (auto&& [k, v] : *t) {
    const std::string key(k.str());
    if (key != "wave_height_m" && key != "wavelength_m" && key != "headings")
      fail(path, v.source(), "unknown key '" + key + "' (wave_height_m, wavelength_m, headings)");
  }
  CalibrationEnvelope e;
  read_range(path, *t, t->source(), "wave_height_m", "m", e.wave_height_min, e.wave_height_max);
  read_range(path, *t, t->source(), "wavelength_m", "m", e.wavelength_min, e.wavelength_max);
  const toml::node* hn = t->get("headings");
  if (!hn) fail(path, t->source(), "headings: missing (e.g. [\"head\"])");
  const toml::array* ha = hn->as_array();
  if (!ha || ha->empty()) fail(path, hn->source(), "headings must be a non-empty array of \"head\" / \"following\"");
  for (const toml::node& h : *ha) {
    const auto s = h.value_exact<std::string>();
    Heading hd;
    if (s && *s == "head") hd = Heading::Head;
    else if (s && *s == "following") hd = Heading::Following;
    else fail(path, h.source(), "headings: each entry must be \"head\" or \"following\"");
    for (const Heading seen : e.headings)
      if (seen == hd) fail(path, h.source(), "headings: \"" + *s + "\" is listed twice");
    e.headings.push_back(hd);
  }
  return e;
}

std::string envelope_toml(const CalibrationEnvelope& e) {
  std::string s = "[envelope]\n";
  s += "wave_height_m = [" + g17(e.wave_height_min) + ", " + g17(e.wave_height_max) + "]\n";
  s += "wavelength_m = [" + g17(e.wavelength_min) + ", " + g17(e.wavelength_max) + "]\n";
  s += "headings = [";
  for (std::size_t i = 0; i < e.headings.size(); ++i)
    s += std::string(i ? ", " : "") + "\"" + heading_name(e.headings[i]) + "\"";
  s += "]\n";
  return s;
}

std::string outside_envelope(const CalibrationEnvelope& e, double H, double lambda, Heading heading) {
  constexpr double kRel = 1e-9;
  std::string why;
  auto add = [&](const std::string& s) { why += (why.empty() ? "" : "; ") + s; };
  auto check = [&](const char* name, double x, double lo, double hi) {
    const std::string fitted = " the fitted " + (lo == hi ? g6(lo) : g6(lo) + "-" + g6(hi)) + " m";
    if (x < lo * (1.0 - kRel)) add(std::string(name) + " = " + g6(x) + " m is below" + fitted);
    else if (x > hi * (1.0 + kRel)) add(std::string(name) + " = " + g6(x) + " m is above" + fitted);
  };
  check("H", H, e.wave_height_min, e.wave_height_max);
  check("lambda", lambda, e.wavelength_min, e.wavelength_max);
  bool heading_ok = false;
  for (const Heading h : e.headings) heading_ok = heading_ok || h == heading;
  if (!heading_ok) add(std::string(heading_name(heading)) + " seas were not in the fit");
  return why;
}

std::string describe_envelope(const CalibrationEnvelope& e) {
  auto range = [](double lo, double hi) { return lo == hi ? g6(lo) : g6(lo) + "-" + g6(hi); };
  std::string s = "H " + range(e.wave_height_min, e.wave_height_max) + " m, lambda " +
                  range(e.wavelength_min, e.wavelength_max) + " m, ";
  for (std::size_t i = 0; i < e.headings.size(); ++i)
    s += std::string(i ? " and " : "") + heading_name(e.headings[i]);
  return s + " seas";
}

std::string calibration_range_note(const CalibrationEnvelope& e, double wave_height, double wavelength,
                                   Heading heading) {
  const std::string why = outside_envelope(e, wave_height, wavelength, heading);
  return why.empty() ? "fitted on " + describe_envelope(e) : why;
}

}  // namespace wavecat
