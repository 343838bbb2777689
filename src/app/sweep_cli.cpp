// `wavecat sweep`: command-line glue around the sweep engine of design/sweep.hpp. Parses the value
// lists, writes the CSV in case order (flushed row by row, so a killed sweep can --resume), draws
// a progress bar on a terminal and prints the per-design weighted mean speed for --sea-states.
#include <CLI/CLI.hpp>

#include "app/case_options.hpp"
#include "app/line_writer.hpp"
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "design/sweep.hpp"
#include "io/files.hpp"
#include "vessel/parameters.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat::app {

namespace {

/// The first characters of every sweep output file (its comment line), checked by --resume.
constexpr std::string_view kSweepCommentPrefix = "# wavecat sweep:";

struct SweepOptions {
  std::vector<std::string> vary;
  std::string wave_height, wavelength, heading = "head";
  std::string sea_states;
  int threads = 0;  // 0: std::thread::hardware_concurrency()
  bool resume = false;
  bool band = false;
  std::string out;
  std::string summary;  // --summary: the weighted-mean table also as a CSV file (--sea-states)
  std::string theory = "airy";
  // Defaults of the core structs, which `forecast` uses too (checked by tests/test_sweep.cpp).
  double depth = WaveSpec{}.depth;
  double dt = RunOptions{}.dt;
  double duration = RunOptions{}.duration;
  std::string vessel_file;
  std::string coefficients_file;
  std::vector<std::string> sets;
  CLI::Option *wave_height_opt = nullptr, *wavelength_opt = nullptr, *heading_opt = nullptr;
};


/// Vessel, coefficients and run settings shared by every case; the same files, --set and checks
/// as `forecast` (case_options.hpp). Consistency is checked per case (a varied parameter may
/// repair or break it): invalid rows.
CaseSpec make_base_case(const SweepOptions& o, std::string& vessel_path, std::string& coef_path) {
  CaseSpec cs;
  load_vessel_and_coefficients(o.vessel_file, o.coefficients_file, o.sets, cs.vessel, cs.coef,
                               &vessel_path, &coef_path);
  apply_run_settings(o.depth, o.dt, o.duration, o.theory, cs);
  return cs;
}

std::vector<Heading> parse_headings(const std::string& text) {
  std::vector<Heading> out;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = text.find(',', b);
    std::string h = text.substr(b, e == std::string::npos ? std::string::npos : e - b);
    while (!h.empty() && h.front() == ' ') h.erase(h.begin());
    while (!h.empty() && h.back() == ' ') h.pop_back();
    Heading hd;
    if (h == "head") hd = Heading::Head;
    else if (h == "following") hd = Heading::Following;
    else throw std::invalid_argument("--heading " + text + ": must be head, following or head,following");
    // Listed twice would run every case twice (as for a value list, sweep.hpp).
    if (std::find(out.begin(), out.end(), hd) != out.end())
      throw std::invalid_argument("--heading " + text + ": " + h + " is listed twice");
    out.push_back(hd);
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

/// The `# wavecat sweep:` line: everything that determines the rows (not --threads, --resume,
/// --out), so an interrupted and an uninterrupted run write the same file.
std::string command_summary(const SweepOptions& o, const SweepSpec& spec, std::size_t ncases,
                            const std::string& vessel_path, const std::string& coef_path) {
  std::string s;
  for (const auto& v : o.vary) s += "--vary " + v + " ";
  if (o.sea_states.empty()) {
    s += "--wave-height " + o.wave_height + " --wavelength " + o.wavelength + " --heading " + o.heading + " ";
  } else {
    s += "--sea-states " + o.sea_states + " ";
  }
  s += "--wave-theory " + o.theory + " --depth " + format_g(o.depth) + " --dt " + format_g(o.dt) + " --duration " +
       format_g(o.duration) + " --vessel " + vessel_path + " --coefficients " + coef_path;
  for (const auto& a : o.sets) s += " --set " + a;
  if (o.band) s += " --band";
  auto count = [](std::size_t n, const char* one) { return std::to_string(n) + " " + one + (n == 1 ? "" : "s"); };
  s += " (" + count(ncases, "case") + ": " + count(design_count(spec), "design") + " x " +
       count(sea_state_count(spec), "sea state") + ")";
  // The varied parameters' columns carry their `wavecat params` names (the design issue asks for
  // them unchanged), so their units are stated here.
  if (!spec.parameters.empty()) {
    s += " units:";
    for (const auto& p : spec.parameters) {
      const ParamInfo* info = find_parameter(p.name);
      s += " " + p.name + " " + (info ? info->unit : std::string("?")) + ";";
    }
    s.pop_back();
  }
  return s;
}


/// done/total, rate and ETA on one terminal line, at most ~10 times a second.
class ProgressBar {
 public:
  ProgressBar(std::size_t already_done, std::size_t total)
      : enabled_(isatty(fileno(stderr)) != 0), base_(already_done), total_(total),
        t0_(std::chrono::steady_clock::now()) {}
  void update(std::size_t done_now, bool final_draw = false) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!final_draw && drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    drawn_ = true;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const std::size_t done = base_ + done_now;
    const double rate = el > 0 ? done_now / el : 0.0;
    const int width = 30;
    const int fill = total_ ? static_cast<int>(width * static_cast<double>(done) / total_) : width;
    std::string bar(fill, '#');
    bar.resize(width, '.');
    char eta[32] = "--:--";
    if (rate > 0) {
      const long s = std::lround((total_ - done) / rate);
      std::snprintf(eta, sizeof eta, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
    }
    std::fprintf(stderr, "\r[%s] %zu/%zu  %.1f cases/s  ETA %s ", bar.c_str(), done, total_, rate, eta);
    if (final_draw) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  std::size_t base_, total_;
  std::chrono::steady_clock::time_point t0_, last_{};
  bool drawn_ = false;
};

int cmd_sweep(const SweepOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  SweepSpec spec;
  for (const auto& v : o.vary) spec.parameters.push_back(parse_vary(v));
  // A value both fixed and varied: the --vary list would silently win (optimise, by contrast,
  // starts from the --set value), so it is refused.
  for (const auto& a : o.sets) {
    const std::string name = assignment_name(a);
    for (const auto& p : spec.parameters)
      if (p.name == name)
        throw std::invalid_argument("--set " + name + ": also varied by --vary " + name + "; give it in one of the two");
  }
  if (!o.sea_states.empty()) {
    for (CLI::Option* opt : {o.wave_height_opt, o.wavelength_opt, o.heading_opt})
      if (opt && opt->count() > 0)
        throw std::invalid_argument("--sea-states: cannot be combined with " + opt->get_name());
    spec.sea_states = read_sea_states(o.sea_states);
  } else {
    if (o.wave_height.empty()) throw std::invalid_argument("--wave-height: required (or --sea-states FILE)");
    if (o.wavelength.empty()) throw std::invalid_argument("--wavelength: required (or --sea-states FILE)");
    spec.wave_heights = parse_value_list(o.wave_height, "--wave-height",
                                         "a number >= 0 m, at most the breaking limit 0.142 tanh(kh) lambda");
    spec.wavelengths = parse_value_list(o.wavelength, "--wavelength", "[0.5, 1000] m");
    spec.headings = parse_headings(o.heading);
  }
  validate_sweep_spec(spec);
  if (o.threads < 0 || o.threads > 4096) throw std::invalid_argument("--threads = " + std::to_string(o.threads) + ": must be in [0, 4096] (0: hardware concurrency)");
  if (o.out.empty()) throw std::invalid_argument("--out: a CSV file name is required");
  if (!o.summary.empty()) {
    if (o.sea_states.empty())
      throw std::invalid_argument("--summary: needs --sea-states (the file holds the weighted mean speed per design over them)");
    if (same_file(o.summary, o.out))  // canonical paths: also ./s.csv, links, files not there yet
      throw std::invalid_argument("--summary " + o.summary + ": the same file as --out; give it another name");
  }
  std::string vessel_path, coef_path;
  spec.base = make_base_case(o, vessel_path, coef_path);
  spec.envelope = coefficients_envelope(o.coefficients_file);  // app/calibrate_cli.cpp
  if (o.band) {
    const std::optional<std::string> cf = coefficients_file_in_use(o.coefficients_file);
    if (cf) spec.band = load_coefficient_covariance(*cf);
    if (!spec.band || spec.band->names.empty())
      throw std::invalid_argument("--band: the coefficients file (" + (cf ? *cf : std::string("none")) +
                                  ") has no [sigma] table, so there is no band to propagate");
  }
  const std::vector<SweepCase> cases = expand_cases(spec);
  // A duration too short for every sea state of the sweep is bad input, refused before the file
  // is touched (it used to become a file of "invalid" rows); too short for some only, those
  // rows say so and the sweep goes on.
  {
    std::string first_refusal;
    bool some_fit = cases.empty();
    for (const SweepCase& c : cases) {
      try {
        require_duration_holds_a_period(RegularWave(sea_state_wave(spec.base.wave, c.sea)), spec.base.run.duration,
                                        spec.base.build.ramp_periods);
        some_fit = true;
        break;
      } catch (const std::invalid_argument& e) {
        if (first_refusal.empty()) first_refusal = name_wave_input(e.what(), c.sea);
      }
    }
    if (!some_fit) throw std::invalid_argument(first_refusal + ", for every sea state of the sweep");
  }
  const std::string header = csv_header(spec);
  const std::vector<std::string> columns = csv_columns(spec);
  const std::string fingerprint = sweep_fingerprint(spec, cases);

  // --resume of a file that is not a sweep's output (wrong --out) is refused rather than
  // overwritten; a sweep killed before its two header lines were complete left a prefix of them.
  // --resume reads the file back and cuts its torn tail: a device, pipe or descriptor
  // (/dev/stdout, whose reopening reaches whatever file the shell redirected) cannot be.
  // An existing file wavecat did not write (a mistyped --out naming the bundled data), a
  // directory, a directory this user cannot write in: refused before the lock creates anything.
  // (--resume vets the file itself just below, a torn first line "# wavec" included.)
  const OutputTarget out_target = resolve_output(o.out, "--out", !o.resume, OutputKind::Sweep);
  // Vetted before the sweep runs, so a bad --summary path does not surface after the work.
  if (!o.summary.empty()) resolve_output(o.summary, "--summary", true, OutputKind::SweepSummary);
  if (o.resume && out_target.in_place)
    throw std::invalid_argument("--resume: --out " + o.out + " is not a regular file; resume needs the sweep's own CSV file");
  if (o.resume) {
    if (std::ifstream head{o.out, std::ios::binary}) {
      std::string start(kSweepCommentPrefix.size(), '\0');
      head.read(start.data(), static_cast<std::streamsize>(start.size()));
      start.resize(static_cast<std::size_t>(head.gcount()));
      if (kSweepCommentPrefix.compare(0, start.size(), start) != 0)
        throw std::runtime_error("--resume: " + o.out + ": not the output of a wavecat sweep (it does not start with '" +
                                 std::string(kSweepCommentPrefix) + "'); remove the file or drop --resume");
    }
  }
  // One writer per output file: a second sweep (or a --resume while the first still runs) on
  // the same --out stops here instead of interleaving rows (io/files.hpp OutputFileLock).
  const OutputFileLock out_lock("--out", o.out);

  // Resume: keep the complete rows of a matching file, drop a torn tail.
  std::vector<bool> done(cases.size(), false);
  ExistingOutput existing;
  if (o.resume) {
    existing = read_existing_output(o.out);
    if (existing.has_header) {
      if (existing.header_line != header)
        throw std::runtime_error("--resume: " + o.out + ": header does not match this sweep's columns "
                                 "(other --vary names, --sea-states or model version); remove the file or drop --resume");
      const std::string tag = "[fingerprint " + fingerprint + "]";
      const auto& cl = existing.comment_line;
      if (cl.size() < tag.size() || cl.compare(cl.size() - tag.size(), tag.size(), tag) != 0)
        throw std::runtime_error("--resume: " + o.out + ": written by a sweep with other settings (its fingerprint differs: "
                                 "--duration, --dt, --depth, --wave-theory, --set, --band, vessel or coefficient values, "
                                 "the coefficients' calibration envelope, the value lists, or a wavecat version that computes them "
                                 "differently); remove the file or drop --resume");
      done = completed_cases(spec, cases, existing, o.out);
    }
  }
  const bool append = o.resume && existing.has_header;
  if (append) {
    std::error_code ec;
    std::filesystem::resize_file(o.out, existing.keep_bytes, ec);
    if (ec) throw std::runtime_error("--out " + o.out + ": cannot truncate the torn last row (" + ec.message() + ")");
  }

  // Per-case speed and status for the summary (resumed rows read back from the file).
  const std::size_t vcol = [&] {
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (columns[k] == "velocity_mean_mps") return k;
    return columns.size();
  }();
  std::vector<double> speed(spec.sea_states.empty() ? 0 : cases.size(), std::numeric_limits<double>::quiet_NaN());
  std::size_t counts[3] = {0, 0, 0};
  std::size_t resumed = 0;
  for (const auto& row : existing.rows) {
    const std::size_t idx = std::stoull(row[0]);
    if (!done[idx]) continue;
    ++resumed;
    const std::string& st = row[columns.size() - 2];
    counts[st == "ok" ? 0 : st == "diverged" ? 1 : 2]++;
    if (!speed.empty() && st == "ok" && vcol < row.size()) speed[idx] = parse_number(row[vcol]).value_or(NAN);
  }

  // Kept rows that are not the cases 0, 1, 2, ... in order (a file edited by hand, rows cut
  // from the middle): the new rows go after them, so the file is put back in case order at the
  // end. An interrupted sweep leaves an in-order prefix and needs none of this.
  bool kept_in_order = true;
  for (std::size_t r = 0; r < existing.rows.size() && kept_in_order; ++r)
    kept_in_order = existing.rows[r][0] == std::to_string(r);

  std::vector<SweepCase> todo;
  todo.reserve(cases.size() - resumed);
  for (const auto& c : cases)
    if (!done[c.index]) todo.push_back(c);

  CheckedLineWriter w("--out", o.out, append, false);
  if (!append) {
    w.line(std::string(kSweepCommentPrefix) + " " + command_summary(o, spec, cases.size(), vessel_path, coef_path) +
           " [fingerprint " + fingerprint + "]");
    w.line(header);
    w.flush();
  }
  SweepRunOptions ro;
  ro.threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  ProgressBar bar(resumed, cases.size());
  std::size_t warned = 0;  // ok rows with force_balance_note's warning in their message
  ro.on_row = [&](const SweepCase& c, const CaseOutcome& out) {
    w.line(csv_row(spec, c, out));
    counts[static_cast<int>(out.status)]++;
    if (out.status == CaseStatus::Ok && !out.message.empty()) ++warned;
    if (!speed.empty() && out.status == CaseStatus::Ok) speed[c.index] = out.result.summary.velocity_mean;
  };
  ro.on_progress = [&](std::size_t n, std::size_t) {
    w.flush();  // rows become visible (and resumable) as soon as they are in order
    InterruptNotice::progress(resumed + n);
    bar.update(n);
  };
  {
    // Ctrl-C (or kill) keeps the finished rows; say how many and how to go on.
    // "At least": rows written since the last in-order flush may be in the file too (stdio
    // flushes a full buffer on its own), the last of them possibly torn; --resume sorts it out.
    const InterruptNotice notice("wavecat sweep: interrupted after at least ", cases.size(),
                                 " cases; the finished rows are in " + o.out +
                                     ": run the same command with --resume to continue");
    InterruptNotice::progress(resumed);
    run_sweep(spec, todo, ro);
  }
  w.close();
  if (!kept_in_order) {
    std::ifstream in(o.out, std::ios::binary);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    if (lines.size() >= 2) {
      auto index = [](const std::string& l) { return std::strtoull(l.c_str(), nullptr, 10); };
      std::stable_sort(lines.begin() + 2, lines.end(),
                       [&](const std::string& a, const std::string& b) { return index(a) < index(b); });
      std::string text;
      for (const auto& l : lines) text += l + "\n";
      write_file_atomically(o.out, text, "--out");  // (a new inode: the lock stays on the old one for the last instants)
    }
  }
  bar.update(todo.size(), true);

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  // The threads that had work: no more than the cases run (at least one).
  const std::size_t used = std::max<std::size_t>(1, std::min<std::size_t>(ro.threads, todo.size()));
  std::printf("wavecat sweep: %zu case%s (%zu ok, %zu diverged, %zu invalid; %zu resumed) written to %s in %.2f s (%zu thread%s)\n",
              cases.size(), cases.size() == 1 ? "" : "s", counts[0], counts[1], counts[2], resumed, o.out.c_str(), secs, used,
              used == 1 ? "" : "s");
  if (warned > 0)
    std::fprintf(stderr,
                 "wavecat: warning: %zu ok row%s of this run carr%s a warning in %s message column: the "
                 "period means do not balance (an unresolved step or an irregular motion; check with a "
                 "smaller --dt)\n",
                 warned, warned == 1 ? "" : "s", warned == 1 ? "ies" : "y", warned == 1 ? "its" : "their");

  if (!spec.sea_states.empty()) {
    const std::size_t ns = spec.sea_states.size();
    double wsum = 0;
    for (const auto& s : spec.sea_states) wsum += s.weight;
    // The table goes to stdout and, with --summary, to that file too (written whole, atomically).
    std::string table = "# wavecat sweep summary: weighted mean speed per design over " + std::to_string(ns) + " sea state" +
                        (ns == 1 ? "" : "s") +
                        " (weights normalised to sum 1; empty when a sea state of weight > 0 failed)\n";
    std::string head = "design";
    for (const auto& p : spec.parameters) head += "," + p.name;
    table += head + ",weighted_mean_speed_mps,failed_sea_states\n";
    for (std::size_t d = 0; d * ns < cases.size(); ++d) {
      double acc = 0;
      std::size_t failed = 0, weighted_failed = 0;
      for (std::size_t j = 0; j < ns; ++j) {
        const double v = speed[d * ns + j];
        // A failed sea state of weight 0 is counted but does not void the mean it has no part in
        // (session-23 probe: one surf-riding state at weight 0 emptied every design's mean).
        if (std::isnan(v)) failed += 1, weighted_failed += spec.sea_states[j].weight != 0.0;
        else if (spec.sea_states[j].weight != 0.0) acc += spec.sea_states[j].weight / wsum * v;
      }
      std::string line = std::to_string(d);
      for (const double v : cases[d * ns].parameter_values) line += "," + format_value(v);
      line += "," + (weighted_failed ? std::string() : format_value(acc)) + "," + std::to_string(failed);
      table += line + "\n";
    }
    std::fputs(table.c_str(), stdout);
    std::fflush(stdout);
    if (!o.summary.empty()) {
      write_file_atomically(o.summary, table, "--summary");
      std::printf("wavecat sweep: weighted mean speeds written to %s\n", o.summary.c_str());
    }
  }
  std::fflush(stdout);
  // Failed cases are rows and the sweep goes on; a sweep in which not one case ran (every row
  // diverged or invalid, none resumed) is an error for the shell.
  if (counts[0] == 0 && resumed == 0 && !cases.empty()) {
    std::fprintf(stderr, "wavecat: error: sweep: no case finished (%zu diverged, %zu invalid; reasons in %s)\n",
                 counts[1], counts[2], o.out.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

/// Registers `wavecat sweep`; `run` is set to the function that executes it once parsed
/// (exceptions propagate to run_cli, which prints the one-line error).
CLI::App* add_sweep_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<SweepOptions>();
  auto* c = app.add_subcommand(
      "sweep",
      "forecasts over the Cartesian product of parameter and sea-state lists, one CSV row per case");
  c->footer(
      "Value lists: V | V1,V2,... | START:STOP:STEP (STOP included when on the step).\n"
      "Case order: the varied parameters in the order given (first slowest), then heading, wave\n"
      "height, wavelength (fastest); with --sea-states the sea states in file order.\n"
      "CSV: '# wavecat sweep: ...' line, header case,wave_height_m,wavelength_m,heading,[weight,]\n"
      "<varied parameters>,<forecast --json keys>,status,message. Only wall_time_ms differs\n"
      "between runs or thread counts; every other column is bit-identical.");
  c->add_option("--vary", o->vary, "NAME=START:STOP:STEP or NAME=V1,V2,... for any parameter of `wavecat params`, in its unit (repeatable)");
  o->wave_height_opt = c->add_option("--wave-height", o->wave_height, "wave height(s) H, m: H | START:STOP:STEP | H1,H2,...");
  o->wavelength_opt = c->add_option("--wavelength", o->wavelength, "wavelength(s), m: same forms");
  o->heading_opt = c->add_option("--heading", o->heading, "head | following | head,following");
  c->add_option("--sea-states", o->sea_states, "CSV wave_height_m,wavelength_m,heading,weight (# comments); replaces the three options above");
  c->add_option("--threads", o->threads, "worker threads (default: hardware concurrency)");
  c->add_flag("--band", o->band, "also compute velocity_std_mps, the +-1 sigma band of V_C from the coefficient covariance (as forecast does; ~19 extra forecasts per case)");
  c->add_option("--summary", o->summary, "with --sea-states: also write the weighted mean speed per design (the table printed at the end) to this CSV file");
  c->add_flag("--resume", o->resume, "keep the complete rows of an existing --out file with the same header and run the rest");
  c->add_option("--out", o->out, "output CSV file (overwritten unless --resume)")->required();
  add_run_setting_options(c, o->theory, o->depth, o->dt, o->duration, "longest simulated time per case, s");
  add_vessel_options(c, o->vessel_file, o->coefficients_file, o->sets);
  run = [o] { return cmd_sweep(*o); };
  return c;
}

}  // namespace wavecat::app
