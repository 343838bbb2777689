#include "vessel/vessel_io.hpp"

#include "io/format.hpp"

#include <cmath>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

#include "io/files.hpp"
#include "vessel/parameters.hpp"

namespace wavecat {

std::string data_root() {
  if (const char* env = std::getenv("WAVECAT_DATA_DIR"); env && *env) return env;
  return WAVECAT_SOURCE_ROOT;
}
std::string default_vessel_path() { return data_root() + "/data/vessels/wave-controller.toml"; }
std::string default_coefficients_path() { return data_root() + "/calibration/coefficients.toml"; }

namespace {
std::string where(const std::string& path, const toml::source_region& r) { return toml_where(path, r); }
}  // namespace

void load_parameter_file(const std::string& path, bool coefficients_file, Vessel& v,
                         Coefficients& c, std::vector<std::string>* unset) {
  const toml::table tbl = parse_toml_file(path);
  const ParamKind want = coefficients_file ? ParamKind::Coefficient : ParamKind::Vessel;
  std::set<std::string> seen;
  for (auto&& [section, node] : tbl) {
    const toml::table* sec = node.as_table();
    if (!sec) {
      // [[hull]] (an array of tables) is a section written with one bracket too many.
      if (node.is_array_of_tables())
        throw std::runtime_error(where(path, node.source()) + ": [[" + std::string(section.str()) +
                                 "]] is an array of tables; write the section as [" + std::string(section.str()) + "]");
      throw std::runtime_error(where(path, node.source()) + ": '" + std::string(section.str()) +
                               "' must be inside a [section]");
    }
    // Coefficient files carry fit results besides [coef]: these tables are read by calibration
    // and validation code, and skipped here. Any other table is a typo and an error.
    if (coefficients_file && section.str() != "coef") {
      static const char* kMeta[] = {"fit", "sigma", "correlation", "identifiable", "envelope", "data"};
      bool known = false;
      for (const char* m : kMeta) known = known || section.str() == m;
      if (!known)
        throw std::runtime_error(where(path, node.source()) + ": unknown table [" +
                                 std::string(section.str()) +
                                 "] (coefficient files hold [coef], [sigma], [correlation], [fit], [identifiable], [envelope], [data])");
      continue;
    }
    for (auto&& [key, val] : *sec) {
      const std::string name = std::string(section.str()) + "." + std::string(key.str());
      const ParamInfo* p = find_parameter(name);
      if (!p || p->kind != want)
        throw std::runtime_error(where(path, val.source()) + ": unknown parameter '" + name +
                                 "' (see `wavecat params`)");
      std::optional<double> x;
      if (auto d = val.value_exact<double>()) x = *d;
      else if (auto i = val.value_exact<int64_t>()) x = static_cast<double>(*i);
      if (!x)
        throw std::runtime_error(where(path, val.source()) + ": " + name + " must be a number" +
                                 (p->unit == "-" ? std::string(" (dimensionless)") : " in " + p->unit));
      try {
        set_parameter(*p, *x, v, c);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(where(path, val.source()) + ": " + e.what());
      }
      seen.insert(name);
    }
  }
  if (seen.empty())
    throw std::runtime_error(path + (coefficients_file
                                         ? ": sets no coefficients (a coefficients file holds them in [coef]; `wavecat params` lists them)"
                                         : ": sets no vessel parameters (a vessel file holds [hull], [foil1] and [foil2]; `wavecat params` lists them)"));
  if (unset) {
    unset->clear();
    for (const auto& p : parameter_table())  // a file written before a later switch is complete without it
      if (p.kind == want && !seen.count(p.name) && !p.later_switch) unset->push_back(p.name);
  }
}

std::string partial_file_warning(const std::string& path, bool coefficients_file,
                                 const std::vector<std::string>& unset) {
  if (unset.empty()) return "";
  std::string names;
  for (std::size_t i = 0; i < unset.size() && i < 4; ++i) names += (i ? ", " : "") + unset[i];
  if (unset.size() > 4) names += ", ...";
  std::string notes;  // what the registry says about omitting a parameter whose default changed
  for (const std::string& name : unset)
    if (const ParamInfo* p = find_parameter(name); p && !p->omitted_note.empty()) notes += "; " + p->omitted_note;
  return "warning: " + path + " does not set " + std::to_string(unset.size()) +
         (coefficients_file ? " coefficient" : " vessel parameter") + (unset.size() == 1 ? "" : "s") +
         " (" + names + "): built-in defaults used" + notes;
}

void write_vessel_file(const std::string& path, const Vessel& v, const std::string& header) {
  std::ostringstream o;
  std::istringstream hs(header);
  for (std::string line; std::getline(hs, line);) o << "# " << line << "\n";
  Coefficients dummy;
  std::string current;
  for (const auto& p : parameter_table()) {
    if (p.kind != ParamKind::Vessel) continue;
    const auto dot = p.name.find('.');
    const std::string sec = p.name.substr(0, dot), key = p.name.substr(dot + 1);
    if (sec != current) {
      o << "\n[" << sec << "]\n";
      current = sec;
    }
    const double x = get_parameter(p, v, dummy);
    // -0 would be TOML's integer -0, read back as +0: written as a float to keep its sign bit.
    o << key << " = " << (x == 0.0 && std::signbit(x) ? std::string("-0.0") : format_shortest(x)) << "  # "
      << p.unit << "\n";
  }
  write_file_atomically(path, o.str());
}

}  // namespace wavecat
