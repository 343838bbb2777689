#include "design/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "io/files.hpp"
#include "io/format.hpp"
#include "sim/simulator.hpp"
#include "vessel/parameters.hpp"

namespace wavecat {
namespace {

std::string short_num(double x) { return format_g(x, 10); }

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = s.find(sep, b);
    out.push_back(s.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return out;
}

double number_or_throw(std::string_view field, std::string_view whole, const std::string& option,
                       const std::string& allowed) {
  const auto x = parse_number(field);
  if (!x)
    throw std::invalid_argument(option + " '" + excerpt(whole) + "': '" + excerpt(trim(field)) +
                                "' is not a finite number" + (allowed.empty() ? "" : " (allowed: " + allowed + ")"));
  return *x;
}

// START + i*STEP, rounded to 15 significant digits when that is within 1e-6 STEP (removes the
// binary noise of e.g. 3*0.1 without merging distinct grid points).
double grid_value(double start, double step, std::size_t i) {
  const double raw = start + static_cast<double>(i) * step;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", raw);
  const double clean = std::strtod(buf, nullptr);
  return std::abs(clean - raw) <= 1e-6 * step ? clean : raw;
}

std::size_t saturating_mul(std::size_t a, std::size_t b) {
  const std::size_t cap = kMaxSweepCases + 1;
  if (a == 0 || b == 0) return 0;
  if (a >= cap || b >= cap || a > cap / b) return cap;
  return std::min(a * b, cap);
}


}  // namespace

const char* status_name(CaseStatus s) {
  switch (s) {
    case CaseStatus::Ok: return "ok";
    case CaseStatus::Diverged: return "diverged";
    case CaseStatus::Invalid: return "invalid";
  }
  return "invalid";
}

// ---- value lists -----------------------------------------------------------------------------

std::vector<double> parse_value_list(std::string_view text, const std::string& option, const std::string& allowed) {
  const std::string_view t = trim(text);
  if (t.empty()) throw std::invalid_argument(option + ": no value given (V, V1,V2,... or START:STOP:STEP)");
  std::vector<double> out;
  if (t.find(':') != std::string_view::npos) {
    const auto parts = split(t, ':');
    if (parts.size() != 3 || t.find(',') != std::string_view::npos)
      throw std::invalid_argument(option + " '" + std::string(t) + "': expected START:STOP:STEP");
    const double start = number_or_throw(parts[0], t, option, allowed);
    const double stop = number_or_throw(parts[1], t, option, allowed);
    const double step = number_or_throw(parts[2], t, option, "a STEP > 0");
    const std::string what = option + " " + std::string(t);
    if (step <= 0.0) throw std::invalid_argument(what + ": STEP must be > 0");
    if (start > stop) throw std::invalid_argument(what + ": START must be <= STOP");
    const double q = (stop - start) / step;
    if (!std::isfinite(q) || q > static_cast<double>(kMaxSweepCases))
      throw std::invalid_argument(what + ": more than " + std::to_string(kMaxSweepCases) + " values");
    const double k = std::round(q);
    const bool on_grid = std::abs(q - k) <= 1e-9 * std::max(1.0, std::abs(q));
    const auto n = static_cast<std::size_t>(on_grid ? k : std::floor(q));
    if (n + 1 > kMaxSweepCases)
      throw std::invalid_argument(what + ": more than " + std::to_string(kMaxSweepCases) + " values");
    out.reserve(n + 1);
    for (std::size_t i = 0; i <= n; ++i) out.push_back(grid_value(start, step, i));
    if (on_grid) out.back() = stop;
    return out;
  }
  for (const auto f : split(t, ',')) {
    const double x = number_or_throw(f, t, option, allowed);
    // A value listed twice would run the same cases twice (rows that differ only in `case`).
    if (std::find(out.begin(), out.end(), x) != out.end())
      throw std::invalid_argument(option + " '" + std::string(t) + "': " + std::string(trim(f)) + " is listed twice");
    out.push_back(x);
  }
  if (out.size() > kMaxSweepCases)
    throw std::invalid_argument(option + ": more than " + std::to_string(kMaxSweepCases) + " values");
  return out;
}

SweepParameter parse_vary(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos)
    throw std::invalid_argument("--vary " + std::string(text) +
                                ": expected NAME=START:STOP:STEP or NAME=V1,V2,...");
  const std::string name(trim(text.substr(0, eq)));
  const ParamInfo* p = find_parameter(name);
  if (!p) throw std::invalid_argument("--vary " + name + ": unknown parameter (see `wavecat params`)");
  SweepParameter sp;
  sp.name = name;
  sp.values = parse_value_list(text.substr(eq + 1), "--vary " + name,
                               "[" + short_num(p->min) + ", " + short_num(p->max) + "] " + p->unit);
  Vessel v;
  Coefficients c;
  for (const double x : sp.values) {
    try {
      set_parameter(*p, x, v, c);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--vary ") + e.what());
    }
    if (p->integer && x != std::floor(x))
      throw std::invalid_argument("--vary " + name + " = " + short_num(x) + ": must be an integer in [" +
                                  short_num(p->min) + ", " + short_num(p->max) + "] " + p->unit);
  }
  return sp;
}

std::vector<SeaState> read_sea_states(const std::string& path) {
  require_regular_file(path, "--sea-states");
  std::ifstream f(path);
  if (!f) throw std::runtime_error("--sea-states " + path + ": cannot open");
  std::vector<SeaState> out;
  std::string line;
  int lineno = 0;
  bool header = false;
  double total = 0;
  auto fail = [&](const std::string& m) {
    throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + m);
  };
  while (std::getline(f, line)) {
    ++lineno;
    // A NUL byte would cut every message quoting the field short (what() is a C string).
    if (const std::size_t z = line.find('\0'); z != std::string::npos)
      fail("NUL byte at column " + std::to_string(z + 1) + ": not a text CSV file");
    // A UTF-8 byte-order mark (spreadsheets write one) is not part of the header.
    if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    // '#' starts a comment, on a line of its own or after the fields.
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    const auto parts = split(t, ',');
    if (!header) {
      const char* want[] = {"wave_height_m", "wavelength_m", "heading", "weight"};
      bool good = parts.size() == 4;
      for (std::size_t i = 0; good && i < 4; ++i) good = trim(parts[i]) == want[i];
      if (!good) fail("expected the header wave_height_m,wavelength_m,heading,weight");
      header = true;
      continue;
    }
    if (parts.size() != 4) fail("expected 4 fields (wave_height_m,wavelength_m,heading,weight), got " + std::to_string(parts.size()));
    SeaState s;
    s.line = lineno;
    const char* names[] = {"wave_height_m", "wavelength_m", "", "weight"};
    double* dst[] = {&s.wave_height, &s.wavelength, nullptr, &s.weight};
    for (int i : {0, 1, 3}) {
      const auto x = parse_number(parts[i]);
      if (!x) fail(std::string(names[i]) + " '" + excerpt(trim(parts[i])) + "' is not a finite number");
      *dst[i] = *x;
    }
    const std::string_view h = trim(parts[2]);
    if (h == "head") s.heading = Heading::Head;
    else if (h == "following") s.heading = Heading::Following;
    else fail("heading '" + std::string(h) + "': must be head or following");
    if (s.wave_height < 0.0) fail("wave_height_m = " + short_num(s.wave_height) + ": must be >= 0 m");
    if (s.wavelength < 0.5 || s.wavelength > 1000.0)
      fail("wavelength_m = " + short_num(s.wavelength) + ": must be in [0.5, 1000] m");
    if (s.weight < 0.0) fail("weight = " + short_num(s.weight) + ": must be >= 0");
    total += s.weight;
    out.push_back(s);
    if (out.size() > kMaxSweepCases) fail("more than " + std::to_string(kMaxSweepCases) + " sea states");
  }
  if (f.bad()) throw std::runtime_error("--sea-states " + path + ": read error");
  if (!header) throw std::runtime_error(path + ": no header wave_height_m,wavelength_m,heading,weight");
  if (out.empty()) throw std::runtime_error(path + ": no sea states");
  if (!(total > 0.0) || !std::isfinite(total))
    throw std::runtime_error(path + ": the weights must have a positive, finite sum");
  return out;
}

void validate_sweep_spec(const SweepSpec& spec) {
  auto bad = [](const std::string& m) { throw std::invalid_argument(m); };
  auto check = [&](double h, double l, const std::string& hopt, const std::string& lopt) {
    if (!std::isfinite(h) || h < 0.0)
      bad(hopt + " = " + short_num(h) + ": must be a finite number >= 0 m (0 = still water)");
    if (!std::isfinite(l) || l < 0.5 || l > 1000.0) bad(lopt + " = " + short_num(l) + ": must be in [0.5, 1000] m");
  };
  if (spec.sea_states.empty()) {
    if (spec.wave_heights.empty()) bad("--wave-height: required (or --sea-states)");
    if (spec.wavelengths.empty()) bad("--wavelength: required (or --sea-states)");
    if (spec.headings.empty()) bad("--heading: no heading given");
    for (double h : spec.wave_heights) check(h, 8.0, "--wave-height", "--wavelength");
    for (double l : spec.wavelengths) check(0.0, l, "--wave-height", "--wavelength");
  } else {
    for (const auto& s : spec.sea_states) {
      check(s.wave_height, s.wavelength, "--sea-states wave_height_m", "--sea-states wavelength_m");
      if (!std::isfinite(s.weight) || s.weight < 0.0) bad("--sea-states weight = " + short_num(s.weight) + ": must be >= 0");
    }
  }
  for (const auto& p : spec.parameters) {
    const ParamInfo* info = find_parameter(p.name);
    if (!info) bad("--vary " + p.name + ": unknown parameter (see `wavecat params`)");
    if (p.values.empty()) bad("--vary " + p.name + ": no values");
    for (std::size_t j = 0; j < spec.parameters.size(); ++j)
      if (&spec.parameters[j] != &p && spec.parameters[j].name == p.name)
        bad("--vary " + p.name + ": given more than once");
  }
}

// ---- cases -----------------------------------------------------------------------------------

std::size_t sea_state_count(const SweepSpec& spec) {
  if (!spec.sea_states.empty()) return std::min(spec.sea_states.size(), kMaxSweepCases + 1);
  return saturating_mul(saturating_mul(spec.headings.size(), spec.wave_heights.size()),
                        spec.wavelengths.size());
}

std::size_t design_count(const SweepSpec& spec) {
  std::size_t n = 1;
  for (const auto& p : spec.parameters) n = saturating_mul(n, p.values.size());
  return n;
}

std::size_t case_count(const SweepSpec& spec) {
  return saturating_mul(design_count(spec), sea_state_count(spec));
}

std::vector<SweepCase> expand_cases(const SweepSpec& spec) {
  const std::size_t n = case_count(spec);
  if (n > kMaxSweepCases) {
    double designs = 1, seas = spec.sea_states.empty()
                                   ? double(spec.headings.size()) * double(spec.wave_heights.size()) *
                                         double(spec.wavelengths.size())
                                   : double(spec.sea_states.size());
    for (const auto& p : spec.parameters) designs *= double(p.values.size());
    char buf[160];
    std::snprintf(buf, sizeof buf, ": %.0f designs x %.0f sea states = %.4g cases, more than the limit of %zu",
                  designs, seas, designs * seas, kMaxSweepCases);
    throw std::invalid_argument(std::string(spec.parameters.empty() ? "--wave-height/--wavelength/--heading"
                                                                    : "--vary") + buf);
  }
  if (n == 0) throw std::invalid_argument("sweep: no cases (an empty value list)");
  std::vector<SeaState> seas = spec.sea_states;
  if (seas.empty())
    for (Heading h : spec.headings)
      for (double H : spec.wave_heights)
        for (double L : spec.wavelengths) seas.push_back(SeaState{H, L, h, 1.0});
  const std::size_t designs = design_count(spec);
  std::vector<SweepCase> out;
  out.reserve(n);
  const std::size_t np = spec.parameters.size();
  std::vector<std::size_t> idx(np, 0);
  for (std::size_t d = 0; d < designs; ++d) {
    std::vector<double> vals(np);
    for (std::size_t k = 0; k < np; ++k) vals[k] = spec.parameters[k].values[idx[k]];
    for (const auto& s : seas) {
      SweepCase c;
      c.index = out.size();
      c.design = d;
      c.parameter_values = vals;
      c.sea = s;
      out.push_back(std::move(c));
    }
    // Odometer: the last parameter runs fastest, the first slowest.
    for (std::size_t k = np; k-- > 0;) {
      if (++idx[k] < spec.parameters[k].values.size()) break;
      idx[k] = 0;
    }
  }
  return out;
}

WaveSpec sea_state_wave(const WaveSpec& base, const SeaState& s) {
  WaveSpec w = base;
  w.height = s.wave_height;
  w.wavelength = s.wavelength;
  w.heading = s.heading;
  return w;
}

CaseSpec case_spec(const SweepSpec& spec, const SweepCase& c) {
  CaseSpec cs = spec.base;
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const ParamInfo* p = find_parameter(spec.parameters[k].name);
    if (!p) throw std::invalid_argument(spec.parameters[k].name + ": unknown parameter");
    set_parameter(*p, c.parameter_values.at(k), cs.vessel, cs.coef);
  }
  check_vessel_consistency(cs.vessel);
  cs.wave = sea_state_wave(spec.base.wave, c.sea);
  return cs;
}

namespace {
std::string one_line(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\r') ch = ' ';
  return s;
}
}  // namespace

std::string name_wave_input(const std::string& message, const SeaState& s) {
  const std::string field = "wave.height = ";
  if (message.rfind(field, 0) != 0) return message;
  const std::string rest = message.substr(field.size());
  return s.line > 0 ? "--sea-states line " + std::to_string(s.line) + ": wave_height_m = " + rest
                    : "--wave-height = " + rest;
}

CaseOutcome run_case(const SweepSpec& spec, const SweepCase& c) {
  CaseOutcome o;
  try {
    o.result = forecast(case_spec(spec, c));
    for (const auto& [k, v] : result_fields(o.result)) {
      // NaN by design: no time to steady in a run that did not settle, no wave or encounter
      // period in still water (written as empty cells).
      if (k == "time_to_steady_s" || k == "wave_period_s" || k == "encounter_period_s" ||
          std::isfinite(v))
        continue;
      o.status = CaseStatus::Diverged;
      o.message = "non-finite result " + k;
      break;
    }
  } catch (const SimulationDiverged& e) {
    o.status = CaseStatus::Diverged;
    o.message = one_line(e.what());
  } catch (const std::exception& e) {
    o.status = CaseStatus::Invalid;
    o.message = one_line(name_wave_input(e.what(), c.sea));
  } catch (...) {
    o.status = CaseStatus::Invalid;
    o.message = "unknown error";
  }
  if (o.status != CaseStatus::Ok) o.result = ForecastResult{};
  // An ok row whose means do not balance says so in its message (forecast prints it as a note).
  if (o.status == CaseStatus::Ok)
    o.message = force_balance_note(o.result.summary, std::isfinite(spec.base.build.switches.tow_speed));
  // The band, on this worker's thread (one thread: the sweep's workers are the parallelism). A
  // perturbed run that fails leaves the column empty, as `forecast` prints no band then.
  if (o.status == CaseStatus::Ok && spec.band) {
    try {
      o.velocity_std = velocity_uncertainty(case_spec(spec, c), *spec.band, 1).sigma;
    } catch (const std::exception&) {
    }
  }
  return o;
}

void run_sweep(const SweepSpec& spec, const std::vector<SweepCase>& cases,
               const SweepRunOptions& opt) {
  const std::size_t n = cases.size();
  if (opt.on_progress) opt.on_progress(0, n);
  if (n == 0) return;
  const std::size_t nthreads =
      std::clamp<std::size_t>(opt.threads < 1 ? 1 : static_cast<std::size_t>(opt.threads), 1, n);

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mu;
  std::condition_variable cv;
  std::map<std::size_t, CaseOutcome> pending;  // finished, not yet delivered (out of order)
  std::exception_ptr worker_error;

  auto worker = [&] {
    try {
      while (!stop.load(std::memory_order_relaxed)) {
        const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
        if (i >= n) break;
        CaseOutcome o = run_case(spec, cases[i]);
        {
          std::lock_guard<std::mutex> lk(mu);
          pending.emplace(i, std::move(o));
        }
        cv.notify_one();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lk(mu);
      if (!worker_error) worker_error = std::current_exception();
      stop = true;
      cv.notify_one();
    }
  };

  std::vector<std::thread> pool;
  pool.reserve(nthreads);
  auto join_all = [&] {
    stop = true;
    for (auto& t : pool)
      if (t.joinable()) t.join();
  };
  try {
    for (std::size_t t = 0; t < nthreads; ++t) pool.emplace_back(worker);
    std::size_t delivered = 0;
    auto last_progress = std::chrono::steady_clock::now();
    std::vector<std::pair<std::size_t, CaseOutcome>> ready;
    while (delivered < n) {
      ready.clear();
      {
        std::unique_lock<std::mutex> lk(mu);
        cv.wait_for(lk, std::chrono::milliseconds(200),
                    [&] { return worker_error || pending.count(delivered) > 0; });
        if (worker_error) std::rethrow_exception(worker_error);
        for (auto it = pending.find(delivered + ready.size()); it != pending.end();
             it = pending.find(delivered + ready.size())) {
          ready.emplace_back(it->first, std::move(it->second));
          pending.erase(it);
        }
      }
      for (auto& [i, o] : ready) {
        if (opt.on_row) opt.on_row(cases[i], o);
        ++delivered;
      }
      const auto now = std::chrono::steady_clock::now();
      if (opt.on_progress && (!ready.empty() || now - last_progress >= std::chrono::milliseconds(200))) {
        opt.on_progress(delivered, n);
        last_progress = now;
      }
    }
  } catch (...) {
    join_all();
    throw;
  }
  join_all();
}

// ---- CSV -------------------------------------------------------------------------------------

std::string format_value(double x) {
  if (std::isnan(x)) return "";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return format_shortest(x);
}

namespace {
/// The fingerprint's number format: %.17g, as every sweep file before session 9 was written with
/// (format_value became the shortest exact form then; the fingerprint must not change with it, or
/// older files would no longer --resume).
std::string fingerprint_value(double x) {
  if (std::isnan(x)) return "";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
}  // namespace

std::string csv_quote(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"') out += "\"\"";
    else if (ch == '\n' || ch == '\r') out += ' ';
    else out += ch;
  }
  out += '"';
  return out;
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (quoted) throw std::invalid_argument("unterminated quoted field");
  out.push_back(std::move(cur));
  return out;
}

std::vector<std::string> csv_columns(const SweepSpec& spec) {
  std::vector<std::string> cols = {"case", "wave_height_m", "wavelength_m", "heading"};
  if (!spec.sea_states.empty()) cols.push_back("weight");
  for (const auto& p : spec.parameters) cols.push_back(p.name);
  for (const auto& kv : result_fields(ForecastResult{})) cols.push_back(kv.first);
  // The rest of `forecast --json`'s keys, in its order (velocity_std_mps empty without --band).
  cols.push_back("velocity_std_mps");
  cols.push_back("in_calibration_range");
  cols.push_back("calibration_range_note");
  cols.push_back("status");
  cols.push_back("message");
  return cols;
}

std::string csv_header(const SweepSpec& spec) {
  std::string h;
  for (const auto& c : csv_columns(spec)) {
    if (!h.empty()) h += ',';
    h += c;
  }
  return h;
}

namespace {
std::vector<std::string> case_fields(const SweepSpec& spec, const SweepCase& c, std::string (*fmt)(double)) {
  std::vector<std::string> f = {std::to_string(c.index), fmt(c.sea.wave_height), fmt(c.sea.wavelength),
                                heading_name(c.sea.heading)};
  if (!spec.sea_states.empty()) f.push_back(fmt(c.sea.weight));
  for (const double v : c.parameter_values) f.push_back(fmt(v));
  return f;
}
}  // namespace

std::vector<std::string> csv_case_fields(const SweepSpec& spec, const SweepCase& c) {
  return case_fields(spec, c, format_value);
}

std::string csv_row(const SweepSpec& spec, const SweepCase& c, const CaseOutcome& o) {
  std::string row;
  for (const auto& f : csv_case_fields(spec, c)) {
    if (!row.empty()) row += ',';
    row += f;
  }
  for (const auto& kv : result_fields(o.result)) {
    row += ',';
    if (o.status == CaseStatus::Ok) row += format_value(kv.second);
  }
  row += ',';
  if (o.status == CaseStatus::Ok && std::isfinite(o.velocity_std)) row += format_value(o.velocity_std);
  row += ',';
  // A property of the sea state, so known for failed cases too.
  std::string note;
  if (spec.envelope) {
    row += outside_envelope(*spec.envelope, c.sea.wave_height, c.sea.wavelength, c.sea.heading).empty() ? "1" : "0";
    note = calibration_range_note(*spec.envelope, c.sea.wave_height, c.sea.wavelength, c.sea.heading);
  }
  row += ',';
  row += csv_quote(note);
  row += ',';
  row += status_name(o.status);
  row += ',';
  row += csv_quote(o.message);
  return row;
}

/// Bumped when the same options give other numbers than before (a change of the numerics, not of
/// an input the fingerprint already holds), so a sweep written before is refused by --resume
/// instead of being continued with rows that do not match its first ones. "22": session 22's
/// 1 % start-up criterion, period means over substeps, the hull-rate and carriage splits and the
/// force-balance message of ok rows (a resumed session-21 file mixed rows 0.7 % apart; review).
/// "23": the forecast's fine phase averages whole encounter periods (sim/simulator.cpp; rows move
/// by up to ~0.1 %). Up to session 21 there was no token: those files are refused as well.
constexpr const char* kSweepResultsVersion = "23";

std::string sweep_fingerprint(const SweepSpec& spec, const std::vector<SweepCase>& cases) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&](std::string_view s) {
    for (const unsigned char ch : s) {
      h ^= ch;
      h *= 1099511628211ull;
    }
    h ^= 0xff;  // field separator
    h *= 1099511628211ull;
  };
  auto num = [&](double x) { add(fingerprint_value(x)); };
  add(csv_header(spec));
  add(std::string("results ") + kSweepResultsVersion);
  add(spec.band ? "band" : "no band");  // rows with and without velocity_std_mps do not mix
  const CaseSpec& b = spec.base;
  for (const auto& p : parameter_table()) {
    // Older sweeps resume: a switch added after sweeps were first written is left out at 0, the
    // value their files meant, also once its default changed (ParamInfo::fingerprint_skips_zero).
    if ((p.later_switch || p.fingerprint_skips_zero) && get_parameter(p, b.vessel, b.coef) == 0.0) continue;
    add(p.name);
    num(get_parameter(p, b.vessel, b.coef));
  }
  num(b.wave.depth);
  num(static_cast<double>(b.wave.theory));
  num(b.wave.x_crest0);
  num(b.wave.rho);
  num(b.wave.g);
  num(b.build.n_strips);
  num(b.build.ramp_periods);
  num(b.build.switches.foil_circulatory);
  num(b.build.switches.hull_resistance);
  num(b.build.switches.froude_krylov_surge_at_rest_depth);
  num(b.build.env.rho);
  num(b.build.env.g);
  num(b.build.env.nu);
  num(b.run.dt);
  num(b.run.duration);
  num(b.run.stop_when_steady);
  num(b.run.average_periods);
  num(b.run.steady_tolerance);
  if (spec.envelope) add(envelope_toml(*spec.envelope));  // decides in_calibration_range
  num(static_cast<double>(cases.size()));
  for (const auto& c : cases)
    for (const auto& f : case_fields(spec, c, fingerprint_value)) add(f);
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

ExistingOutput read_existing_output(const std::string& path) {
  ExistingOutput ex;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return ex;
  ex.exists = true;
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open for reading");
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw std::runtime_error(path + ": read error");
  const std::string text = ss.str();
  std::size_t pos = 0;
  int lineno = 0;
  while (pos < text.size()) {
    const std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) break;  // torn last line: dropped
    ++lineno;
    std::string line = text.substr(pos, e - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = e + 1;
    if (lineno == 1) {
      ex.comment_line = line;
    } else if (lineno == 2) {
      ex.header_line = line;
      ex.has_header = true;
      ex.keep_bytes = pos;
    } else {
      try {
        ex.rows.push_back(split_csv_line(line));
      } catch (const std::invalid_argument& e2) {
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": malformed row (" + e2.what() + ")");
      }
      ex.keep_bytes = pos;
    }
  }
  if (!ex.has_header) ex.keep_bytes = 0;
  return ex;
}

std::vector<bool> completed_cases(const SweepSpec& spec, const std::vector<SweepCase>& cases,
                                  const ExistingOutput& existing, const std::string& path) {
  std::vector<bool> done(cases.size(), false);
  const std::size_t ncols = csv_columns(spec).size();
  for (std::size_t r = 0; r < existing.rows.size(); ++r) {
    const auto& row = existing.rows[r];
    const std::string where = path + ":" + std::to_string(r + 3) + ": ";
    if (row.size() != ncols)
      throw std::runtime_error(where + std::to_string(row.size()) + " fields, expected " + std::to_string(ncols));
    char* end = nullptr;
    const unsigned long long idx = std::strtoull(row[0].c_str(), &end, 10);
    if (row[0].empty() || *end != '\0' || idx >= cases.size())
      throw std::runtime_error(where + "case '" + row[0] + "' is not a case of this sweep");
    // Compared as numbers where both are (files before session 9 wrote %.17g, "0.10000000000000001"
    // for what is now "0.1": the same double), else as text (the heading).
    const auto expect = csv_case_fields(spec, cases[idx]);
    for (std::size_t k = 0; k < expect.size(); ++k) {
      const auto a = parse_number(row[k]), b = parse_number(expect[k]);
      if (a && b ? *a != *b : row[k] != expect[k])
        throw std::runtime_error(where + "case " + row[0] + " has " + csv_columns(spec)[k] + " = " + row[k] +
                                 ", this sweep has " + expect[k] + " (the value lists differ)");
    }
    const std::string& st = row[ncols - 2];
    if (st != "ok" && st != "diverged" && st != "invalid")
      throw std::runtime_error(where + "status '" + st + "' is not ok, diverged or invalid");
    // An ok row's results are numbers (or empty: null values such as still water's periods);
    // a row edited or damaged into text would be kept as a finished case (session-13 audit).
    if (st == "ok")
      for (std::size_t k = expect.size(); k + 2 < ncols; ++k)
        if (k + 3 != ncols && !row[k].empty() && !parse_number(row[k]))  // (not the range note: text)
          throw std::runtime_error(where + "case " + row[0] + " has " + csv_columns(spec)[k] + " = '" + row[k] +
                                   "', not a number; remove the row (it is then computed again) or the file");
    if (done[idx]) throw std::runtime_error(where + "case " + row[0] + " appears twice");
    done[idx] = true;
  }
  return done;
}

}  // namespace wavecat
