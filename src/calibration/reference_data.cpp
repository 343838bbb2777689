#include "calibration/reference_data.hpp"
#include "waves/regular_wave.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "io/files.hpp"
#include "vessel/vessel_io.hpp"

namespace wavecat {

// ---------------------------------------------------------------------------------------------
// CSV reader

void throw_csv_error(const std::string& path, int line, int column, const std::string& message) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ":" + std::to_string(column) +
                           ": " + message);
}

namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// 1-based character position of byte offset `pos` in `line` (UTF-8 continuation bytes are not
// counted, so a non-ASCII comment or name does not shift the column).
int char_column(std::string_view line, std::size_t pos) {
  int col = 1;
  for (std::size_t i = 0; i < pos && i < line.size(); ++i)
    if ((static_cast<unsigned char>(line[i]) & 0xC0) != 0x80) ++col;
  return col;
}

struct RawField {
  std::string_view text;  // trimmed
  std::size_t pos = 0;    // byte offset of the first non-blank char (or of the field if empty)
};

std::vector<RawField> split_fields(std::string_view line) {
  std::vector<RawField> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::size_t b = start, e = end;
    while (b < e && is_blank(line[b])) ++b;
    while (e > b && is_blank(line[e - 1])) --e;
    out.push_back({line.substr(b, e - b), b < end ? b : start});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::optional<double> parse_double(std::string_view t) {
  if (t.empty()) return std::nullopt;
  const char* b = t.data();
  const char* e = b + t.size();
  if (*b == '+') {
    ++b;
    if (b == e || *b == '-' || *b == '+') return std::nullopt;
  }
  double x = 0;
  const auto [ptr, ec] = std::from_chars(b, e, x, std::chars_format::general);
  if (ec != std::errc() || ptr != e || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::string joined_names(const std::vector<CsvColumn>& cols) {
  std::string s;
  for (const auto& c : cols) s += (s.empty() ? "" : ",") + c.name;
  return s;
}

}  // namespace

CsvTable read_csv_strict(const std::string& path, const std::vector<CsvColumn>& expected) {
  require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");

  CsvTable table;
  table.path = path;
  table.columns = expected;
  std::vector<int> file_to_expected;  // file column index -> expected column index
  bool have_header = false;
  std::string buf;
  int line_no = 0;
  while (std::getline(in, buf)) {
    ++line_no;
    if (!buf.empty() && buf.back() == '\r') buf.pop_back();
    // A NUL byte would cut every message quoting the field short (what() is a C string).
    if (const std::size_t z = buf.find('\0'); z != std::string::npos)
      throw_csv_error(path, line_no, static_cast<int>(z) + 1, "NUL byte: not a text CSV file");
    std::string_view line(buf);
    if (line_no == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // BOM
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') continue;  // blank or comment

    const std::vector<RawField> raw = split_fields(line);
    if (!have_header) {
      have_header = true;
      std::vector<bool> seen(expected.size(), false);
      for (const RawField& f : raw) {
        const int col = char_column(line, f.pos);
        if (f.text.empty()) throw_csv_error(path, line_no, col, "empty column name in header");
        const auto it = std::find_if(expected.begin(), expected.end(),
                                     [&](const CsvColumn& c) { return c.name == f.text; });
        if (it == expected.end())
          throw_csv_error(path, line_no, col,
                          "unknown column '" + std::string(f.text) + "' (expected " +
                              joined_names(expected) + ")");
        const auto k = static_cast<std::size_t>(it - expected.begin());
        if (seen[k]) throw_csv_error(path, line_no, col, "duplicate column '" + it->name + "'");
        seen[k] = true;
        file_to_expected.push_back(static_cast<int>(k));
      }
      for (std::size_t k = 0; k < expected.size(); ++k)
        if (!seen[k])
          throw_csv_error(path, line_no, 1,
                          "missing column '" + expected[k].name + "' (expected " +
                              joined_names(expected) + ")");
      continue;
    }

    if (raw.size() != expected.size()) {
      const int col = raw.size() > expected.size()
                          ? char_column(line, raw[expected.size()].pos)
                          : char_column(line, line.size());
      throw_csv_error(path, line_no, col,
                      "expected " + std::to_string(expected.size()) + " fields, found " +
                          std::to_string(raw.size()));
    }
    CsvRow row;
    row.line = line_no;
    row.fields.resize(expected.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const CsvColumn& c = expected[static_cast<std::size_t>(file_to_expected[i])];
      CsvField& out = row.fields[static_cast<std::size_t>(file_to_expected[i])];
      out.text = std::string(raw[i].text);
      out.column = char_column(line, raw[i].pos);
      if (raw[i].text.empty()) {
        if (c.kind == CsvKind::OptionalNumber) continue;
        throw_csv_error(path, line_no, out.column, "empty value in column '" + c.name + "'");
      }
      if (c.kind == CsvKind::Text) continue;
      out.number = parse_double(raw[i].text);
      if (!out.number)
        throw_csv_error(path, line_no, out.column,
                        "malformed number '" + out.text + "' in column '" + c.name + "'");
    }
    table.rows.push_back(std::move(row));
  }
  if (!have_header) throw_csv_error(path, line_no + 1, 1, "missing header row");
  if (table.rows.empty()) throw_csv_error(path, line_no + 1, 1, "no data rows");
  return table;
}

// ---------------------------------------------------------------------------------------------
// Reference data

namespace {

const std::string kCfdVelocity = "cfd_velocity";
const std::string kCfdThrust = "cfd_thrust";
const std::string kCfdResistance = "cfd_resistance";
const std::string kTankVelocity = "tank_velocity";
const std::string kTankVelocityCfd = "tank_velocity_cfd";

void require_positive(const CsvTable& t, const CsvRow& r, std::size_t k) {
  if (*r.fields[k].number <= 0.0)
    throw_csv_error(t.path, r.line, r.fields[k].column,
                    t.columns[k].name + " must be positive, got " + r.fields[k].text);
  // And plausible for its unit (the session-13 audit fitted against a reference speed of 1e9
  // m/s without a word): a speed above 10 m/s (the tow-speed limit; the paper's boat sails
  // 0.2-0.8 m/s) or a force above 100 kN is a typo, not a measurement of this vessel.
  const std::string& name = t.columns[k].name;
  auto ends_with = [&](const char* suffix) {
    const std::size_t n = std::char_traits<char>::length(suffix);
    return name.size() >= n && name.compare(name.size() - n, n, suffix) == 0;
  };
  const double limit = ends_with("_mps") ? 10.0 : ends_with("_N") ? 1e5 : 0.0;
  if (limit > 0.0 && *r.fields[k].number > limit)
    throw_csv_error(t.path, r.line, r.fields[k].column,
                    name + " = " + r.fields[k].text + ": must be at most " + (limit == 10.0 ? "10 m/s" : "1e5 N"));
}

// Rejects a second row with the same key; `key_field` is where the error points.
template <class Key>
void check_unique(std::map<Key, int>& seen, const Key& key, const CsvTable& t, const CsvRow& r,
                  std::size_t key_field, const std::string& what) {
  const auto [it, inserted] = seen.emplace(key, r.line);
  if (!inserted)
    throw_csv_error(t.path, r.line, r.fields[key_field].column,
                    "duplicate row for " + what + " (first at line " +
                        std::to_string(it->second) + ")");
}

// Points of a wave-height / wavelength / value table; `value_field` is the value column, the
// source table is `source_table` or, if source_field >= 0, that column's text.
std::vector<ReferencePoint> load_hl(const CsvTable& t, const std::string& dataset,
                                    std::size_t value_field, const std::string& source_table,
                                    int source_field = -1) {
  std::vector<ReferencePoint> out;
  std::map<std::pair<double, double>, int> seen;
  for (const CsvRow& r : t.rows) {
    require_positive(t, r, 0);
    require_positive(t, r, 1);
    ReferencePoint p;
    p.wave_height_m = *r.fields[0].number;
    p.wavelength_m = *r.fields[1].number;
    // A sea state the wave model cannot represent (above the breaking limit, lambda > 1000 m) is
    // refused here with its file and line, not at the first fitting forecast ("the model fails
    // at the start coefficients: wave.height = 5 ..." named no file). Checked at the paper's
    // 10 m depth (the CFD domain and the tank), the default of every fit.
    try {
      WaveSpec ws;
      ws.height = p.wave_height_m;
      ws.wavelength = p.wavelength_m;
      ws.depth = 10.0;
      (void)RegularWave(ws);
    } catch (const std::invalid_argument& e) {
      throw_csv_error(t.path, r.line, r.fields[0].column, std::string("not a sea state the model can run: ") + e.what());
    }
    p.value = r.fields[value_field].number;
    // A value of 0 (or below) cannot be a relative error's reference; an empty cell stays missing.
    if (p.value) require_positive(t, r, value_field);
    p.dataset = dataset;
    p.source_table =
        source_field >= 0 ? r.fields[static_cast<std::size_t>(source_field)].text : source_table;
    p.line = r.line;
    check_unique(seen, std::pair{p.wave_height_m, p.wavelength_m}, t, r, 0,
                 "wave_height_m = " + r.fields[0].text + ", wavelength_m = " + r.fields[1].text);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<CsvColumn> hl_columns(const std::string& value_name, CsvKind kind) {
  return {{"wave_height_m", CsvKind::Number}, {"wavelength_m", CsvKind::Number}, {value_name, kind}};
}

bool valid_source_table(std::string_view s) {
  // "12" or "12;13": table numbers separated by ';'.
  if (s.empty() || s.front() == ';' || s.back() == ';') return false;
  char prev = 0;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || c == ';')) return false;
    if (c == ';' && prev == ';') return false;
    prev = c;
  }
  return true;
}

}  // namespace

const std::vector<std::string>& reference_dataset_names() {
  static const std::vector<std::string> names = {kCfdVelocity, kCfdThrust, kCfdResistance,
                                                 kTankVelocity, kTankVelocityCfd};
  return names;
}

const std::vector<ReferencePoint>& ReferenceSet::dataset(std::string_view name) const {
  if (name == kCfdVelocity) return cfd_velocity;
  if (name == kCfdThrust) return cfd_thrust;
  if (name == kCfdResistance) return cfd_resistance;
  if (name == kTankVelocity) return tank_velocity;
  if (name == kTankVelocityCfd) return tank_velocity_cfd;
  throw std::invalid_argument("unknown reference dataset '" + std::string(name) + "'");
}

std::string default_reference_dir() { return data_root() + "/data/reference"; }

ReferenceSet load_reference_data(const std::string& dir) {
  {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
      throw std::runtime_error("reference data directory " + dir + " (--data): " +
                               (std::filesystem::exists(dir, ec) ? "not a directory" : "directory not found") +
                               " (it must hold cfd_velocity.csv, cfd_thrust.csv, cfd_resistance.csv and tank_velocity.csv)");
  }
  ReferenceSet set;
  set.directory = dir;
  const auto file = [&](const char* name) { return dir + "/" + name; };

  // Table 11: all 16 cells present.
  set.cfd_velocity = load_hl(
      read_csv_strict(file("cfd_velocity.csv"), hl_columns("velocity_mean_mps", CsvKind::Number)),
      kCfdVelocity, 2, "11");
  // Tables 9 and 10: H = 0.15 m, lambda = 12 m is not in the paper (empty field -> missing).
  set.cfd_thrust = load_hl(read_csv_strict(file("cfd_thrust.csv"),
                                           hl_columns("thrust_total_mean_N", CsvKind::OptionalNumber)),
                           kCfdThrust, 2, "9");
  set.cfd_resistance =
      load_hl(read_csv_strict(file("cfd_resistance.csv"),
                              hl_columns("hull_resistance_mean_N", CsvKind::OptionalNumber)),
              kCfdResistance, 2, "10");

  // Tables 12 and 13.
  {
    const CsvTable t = read_csv_strict(file("tank_velocity.csv"),
                                       {{"wave_height_m", CsvKind::Number},
                                        {"wavelength_m", CsvKind::Number},
                                        {"velocity_tank_mps", CsvKind::Number},
                                        {"velocity_cfd_mps", CsvKind::Number},
                                        {"source_table", CsvKind::Text}});
    for (const CsvRow& r : t.rows)
      if (!valid_source_table(r.fields[4].text))
        throw_csv_error(t.path, r.line, r.fields[4].column,
                        "malformed source_table '" + r.fields[4].text +
                            "' (expected table numbers separated by ';', e.g. 12;13)");
    set.tank_velocity = load_hl(t, kTankVelocity, 2, "", 4);
    set.tank_velocity_cfd = load_hl(t, kTankVelocityCfd, 3, "", 4);
  }

  // Table 2.
  {
    const CsvTable t = read_csv_strict(
        file("cfd_grid_study.csv"),
        {{"grid", CsvKind::Text}, {"cells", CsvKind::Number}, {"thrust_total_mean_N", CsvKind::Number},
         {"hull_resistance_mean_N", CsvKind::Number}, {"velocity_mean_mps", CsvKind::Number},
         {"wave_amplitude_m", CsvKind::Number}});
    std::map<std::string, int> seen;
    for (const CsvRow& r : t.rows) {
      require_positive(t, r, 1);
      const double cells = *r.fields[1].number;
      if (cells != std::floor(cells))
        throw_csv_error(t.path, r.line, r.fields[1].column,
                        "cells must be a whole number, got " + r.fields[1].text);
      check_unique(seen, r.fields[0].text, t, r, 0, "grid '" + r.fields[0].text + "'");
      set.grid_study.push_back({r.fields[0].text, cells, *r.fields[2].number, *r.fields[3].number,
                                *r.fields[4].number, *r.fields[5].number});
    }
  }

  // Table 4.
  {
    const CsvTable t = read_csv_strict(
        file("cfd_time_step_study.csv"),
        {{"time_step_s", CsvKind::Number}, {"thrust_total_mean_N", CsvKind::Number},
         {"hull_resistance_mean_N", CsvKind::Number}, {"velocity_mean_mps", CsvKind::Number},
         {"wave_amplitude_m", CsvKind::Number}});
    std::map<double, int> seen;
    for (const CsvRow& r : t.rows) {
      require_positive(t, r, 0);
      check_unique(seen, *r.fields[0].number, t, r, 0, "time_step_s = " + r.fields[0].text);
      set.time_step_study.push_back({*r.fields[0].number, *r.fields[1].number,
                                     *r.fields[2].number, *r.fields[3].number,
                                     *r.fields[4].number});
    }
  }
  return set;
}

const ReferencePoint* find_point(const std::vector<ReferencePoint>& points, double wave_height_m,
                                 double wavelength_m) {
  for (const ReferencePoint& p : points)
    if (std::abs(p.wave_height_m - wave_height_m) <= 1e-9 &&
        std::abs(p.wavelength_m - wavelength_m) <= 1e-9)
      return &p;
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Hash

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t seed) {
  std::uint64_t h = seed;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

namespace {

std::string num(double x) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);  // shortest round trip
  return ec == std::errc() ? std::string(buf, ptr) : std::string("?");
}

}  // namespace

std::string data_hash(const ReferenceSet& set) {
  // Canonical text: a version tag, then every dataset in a fixed order with its rows sorted by
  // key, one row per line, fields separated by ','. The directory and file comments are not part
  // of it.
  std::string canon = "wavecat-reference-data-v1\n";
  for (const std::string& name : reference_dataset_names()) {
    std::vector<const ReferencePoint*> rows;
    for (const ReferencePoint& p : set.dataset(name)) rows.push_back(&p);
    std::sort(rows.begin(), rows.end(), [](const ReferencePoint* a, const ReferencePoint* b) {
      return std::pair{a->wave_height_m, a->wavelength_m} <
             std::pair{b->wave_height_m, b->wavelength_m};
    });
    canon += "[" + name + "]\n";
    for (const ReferencePoint* p : rows)
      canon += num(p->wave_height_m) + "," + num(p->wavelength_m) + "," +
               (p->value ? num(*p->value) : std::string("NA")) + "," + p->source_table + "\n";
  }
  std::vector<const GridStudyRow*> grid;
  for (const auto& g : set.grid_study) grid.push_back(&g);
  std::sort(grid.begin(), grid.end(),
            [](const GridStudyRow* a, const GridStudyRow* b) { return a->grid < b->grid; });
  canon += "[cfd_grid_study]\n";
  for (const GridStudyRow* g : grid)
    canon += g->grid + "," + num(g->cells) + "," + num(g->thrust_total_mean_N) + "," +
             num(g->hull_resistance_mean_N) + "," + num(g->velocity_mean_mps) + "," +
             num(g->wave_amplitude_m) + "\n";
  std::vector<const TimeStepStudyRow*> steps;
  for (const auto& s : set.time_step_study) steps.push_back(&s);
  std::sort(steps.begin(), steps.end(), [](const TimeStepStudyRow* a, const TimeStepStudyRow* b) {
    return a->time_step_s < b->time_step_s;
  });
  canon += "[cfd_time_step_study]\n";
  for (const TimeStepStudyRow* s : steps)
    canon += num(s->time_step_s) + "," + num(s->thrust_total_mean_N) + "," +
             num(s->hull_resistance_mean_N) + "," + num(s->velocity_mean_mps) + "," +
             num(s->wave_amplitude_m) + "\n";

  const std::uint64_t h = fnv1a64(canon);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 0; i < 16; ++i) out[static_cast<std::size_t>(15 - i)] = kHex[(h >> (4 * i)) & 0xF];
  return out;
}

}  // namespace wavecat
