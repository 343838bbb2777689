#include "calibration/uncertainty.hpp"
#include "io/format.hpp"
#include "io/files.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <toml++/toml.h>

#include "vessel/parameters.hpp"

namespace wavecat {

Eigen::MatrixXd CoefficientCovariance::covariance() const {
  return sigma.asDiagonal() * correlation * sigma.asDiagonal();
}

namespace {

std::string where(const std::string& path, const toml::node& n) {
  return path + ":" + std::to_string(n.source().begin.line) + ":" +
         std::to_string(n.source().begin.column);
}

[[noreturn]] void fail(const std::string& path, const toml::node& n, const std::string& m) {
  throw std::runtime_error(where(path, n) + ": " + m);
}

std::optional<double> number(const toml::node& n) {
  if (auto d = n.value_exact<double>()) return *d;
  if (auto i = n.value_exact<int64_t>()) return static_cast<double>(*i);
  return std::nullopt;
}

}  // namespace

std::optional<CoefficientCovariance> load_coefficient_covariance(const std::string& path) {
  const toml::table tbl = parse_toml_file(path);
  const toml::table* sig = tbl["sigma"].as_table();
  // [identifiable] is what calibrate concluded per fitted coefficient. Nothing is computed from
  // it, but a hand-edited file must not contradict itself: every entry names a coefficient and
  // is true or false, and a coefficient called not identifiable has no sigma.
  if (const toml::node* idn = tbl.get("identifiable")) {
    const toml::table* id = idn->as_table();
    if (!id) fail(path, *idn, "[identifiable] must be a table of coefficient = true | false");
    for (auto&& [k, n] : *id) {
      const std::string key(k.str());
      const ParamInfo* p = find_parameter("coef." + key);
      if (!p || p->kind != ParamKind::Coefficient) fail(path, n, "[identifiable] " + key + ": not a model coefficient");
      const auto b = n.value_exact<bool>();
      if (!b) fail(path, n, "[identifiable] " + key + " must be true or false");
      if (!*b && sig && sig->contains(key))
        fail(path, n, "[identifiable] " + key + " = false, but [sigma] gives it a standard deviation");
    }
  }
  if (!sig || sig->empty()) return std::nullopt;
  CoefficientCovariance cov;
  cov.path = path;
  std::vector<double> s;
  for (auto&& [k, n] : *sig) {
    const std::string name = "coef." + std::string(k.str());
    const ParamInfo* p = find_parameter(name);
    if (!p || p->kind != ParamKind::Coefficient) fail(path, n, "[sigma] " + std::string(k.str()) + ": not a model coefficient");
    const auto x = number(n);
    if (!x || !std::isfinite(*x) || !(*x > 0)) fail(path, n, "[sigma] " + std::string(k.str()) + " must be a finite number > 0");
    // A standard deviation wider than the coefficient's whole allowed range says nothing (a
    // sigma of 1e6 on [0, 2] gave "V_C +- 1.06e+05 m/s"; session-13 audit).
    if (*x > p->max - p->min)
      fail(path, n, "[sigma] " + std::string(k.str()) + " = " + format_g(*x, 6) + ": must be at most the width of its allowed range [" +
                        format_g(p->min, 6) + ", " + format_g(p->max, 6) + "]");
    cov.names.push_back(name);
    s.push_back(*x);
  }
  const std::size_t n = s.size();
  cov.sigma = Eigen::Map<Eigen::VectorXd>(s.data(), static_cast<Eigen::Index>(n));
  cov.correlation = Eigen::MatrixXd::Identity(n, n);
  const toml::table* cor = tbl["correlation"].as_table();
  if (n > 1 && !cor)
    throw std::runtime_error(path + ": [sigma] has " + std::to_string(n) + " coefficients but there is no [correlation] table");
  if (cor) {
    const toml::array* names = (*cor)["names"].as_array();
    if (!names) fail(path, *cor, "[correlation] needs names = [...]");
    std::vector<std::string> order;
    for (const auto& e : *names) {
      auto v = e.value_exact<std::string>();
      if (!v) fail(path, e, "[correlation] names must be strings");
      order.push_back("coef." + *v);
    }
    std::vector<std::size_t> idx;
    for (const auto& o : order) {
      const auto it = std::find(cov.names.begin(), cov.names.end(), o);
      if (it == cov.names.end()) fail(path, *names, "[correlation] " + o + " has no [sigma]");
      idx.push_back(static_cast<std::size_t>(it - cov.names.begin()));
    }
    if (order.size() != n) fail(path, *names, "[correlation] names must list exactly the coefficients of [sigma]");
    for (std::size_t a = 0; a < n; ++a) {
      const std::string key = order[a].substr(5);
      const toml::node* row = cor->get(key);
      if (!row) fail(path, *cor, "[correlation] has no row '" + key + "'");
      const toml::array* arr = row->as_array();
      if (!arr || arr->size() != n) fail(path, *row, "[correlation] " + key + " must be an array of " + std::to_string(n) + " numbers");
      for (std::size_t b = 0; b < n; ++b) {
        const auto x = number(*arr->get(b));
        if (!x || !std::isfinite(*x) || std::abs(*x) > 1.0 + 1e-12)
          fail(path, *arr->get(b), "[correlation] " + key + ": entries must be numbers in [-1, 1]");
        cov.correlation(static_cast<Eigen::Index>(idx[a]), static_cast<Eigen::Index>(idx[b])) = *x;
      }
      if (std::abs(cov.correlation(idx[a], idx[a]) - 1.0) > 1e-9)
        fail(path, *row, "[correlation] " + key + ": diagonal entry must be 1");
    }
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < a; ++b)
        if (std::abs(cov.correlation(a, b) - cov.correlation(b, a)) > 1e-9)
          fail(path, *cor, "[correlation] is not symmetric (" + cov.names[a].substr(5) + ", " + cov.names[b].substr(5) + ")");
    // A symmetric matrix with unit diagonal and entries in [-1, 1] need not be a correlation
    // matrix: -0.9 everywhere off the diagonal has negative eigenvalues, and the propagated
    // variance came out negative and was floored to a band of +- 0. Round-off of a written
    // matrix (17 digits) stays far above -1e-9.
    if (n > 0) {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov.correlation, Eigen::EigenvaluesOnly);
      const double lmin = es.eigenvalues().minCoeff();
      if (!(lmin > -1e-9)) {
        char b[96];
        std::snprintf(b, sizeof b, "%.3g", lmin);
        fail(path, *cor, std::string("[correlation] is not a correlation matrix: not positive semi-definite (smallest eigenvalue ") + b + ")");
      }
    }
  }
  if (const toml::table* fit = tbl["fit"].as_table()) {
    // The run options of the band's perturbed forecasts: the ranges `calibrate` accepts in its
    // [run] table (a fractional average_periods was cast to 0 and a huge one overflowed).
    auto num = [&](const char* k, double& out, double lo, double hi, bool lo_inclusive, bool integer) {
      if (const toml::node* nn = fit->get(k)) {
        const auto x = number(*nn);
        char b[160];
        std::snprintf(b, sizeof b, "[fit] %s must be %s in %s%g, %g]", k, integer ? "an integer" : "a number",
                      lo_inclusive ? "[" : "(", lo, hi);
        if (!x || !std::isfinite(*x) || !(lo_inclusive ? *x >= lo : *x > lo) || *x > hi ||
            (integer && *x != std::floor(*x)))
          fail(path, *nn, b);
        out = *x;
      }
    };
    double ap = cov.eval.average_periods;
    num("dt", cov.eval.dt, kMinTimeStep, kMaxTimeStep, true, false);
    num("duration", cov.eval.duration, 0.0, 1e5, false, false);
    num("average_periods", ap, 1, 1000, true, true);
    num("depth", cov.eval.depth, 0.0, 1e4, false, false);
    cov.eval.average_periods = static_cast<int>(ap);
    if (const toml::node* tn = fit->get("theory")) {
      const auto t = tn->value<std::string>();
      if (!t || (*t != "airy" && *t != "stokes5")) fail(path, *tn, "[fit] theory must be \"airy\" or \"stokes5\"");
      cov.eval.theory = *t == "stokes5" ? WaveTheory::Stokes5 : WaveTheory::Airy;
    }
  }
  return cov;
}

VelocityUncertainty velocity_uncertainty(const CaseSpec& cs, const CoefficientCovariance& cov,
                                         int threads) {
  EvalOptions eo = cov.eval;
  eo.dt = cs.run.dt;
  eo.depth = cs.wave.depth;
  eo.theory = cs.wave.theory;
  eo.heading = cs.wave.heading;
  const std::size_t n = cov.names.size();
  struct Pt { Coefficients c; double h; };
  std::vector<Pt> pts;  // 0 = nominal, then (minus, plus) per coefficient
  pts.push_back({cs.coef, 0});
  std::vector<double> hs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ParamInfo* p = find_parameter(cov.names[i]);
    const double x = get_parameter(*p, cs.vessel, cs.coef);
    const double h = cov.sigma[static_cast<Eigen::Index>(i)];
    double lo = std::max(p->min, x - h), hi = std::min(p->max, x + h);
    Vessel v = cs.vessel;
    Coefficients a = cs.coef, b = cs.coef;
    if (p->later_switch) {
      // A switch whose 0 means "off" (coef.hinge_stiffness_stern = 0: the stern pair takes the
      // bow's multiplier): the difference must not step onto 0, a jump to another model (the band
      // at 0.25 m / 8 m went 0.015 -> 0.10 m/s at 0; review), and at 0 the term is off, so it
      // contributes nothing.
      if (x == 0.0) lo = hi = 0.0;
      else lo = std::max(lo, 0.5 * x);
    }
    set_parameter(*p, lo, v, a);
    set_parameter(*p, hi, v, b);
    hs[i] = hi - lo;
    pts.push_back({a, 0});
    pts.push_back({b, 0});
  }
  std::vector<CellOutput> out(pts.size());
  parallel_for(static_cast<int>(pts.size()), threads, [&](int k) {
    out[k] = evaluate_cell(cs.vessel, pts[k].c, cs.wave.height, cs.wave.wavelength, eo);
  });
  for (const auto& o : out)
    if (!o.ok) throw std::runtime_error("velocity uncertainty: a perturbed forecast failed: " + o.error);
  VelocityUncertainty u;
  u.velocity = out[0].velocity;
  Eigen::VectorXd g(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    g[static_cast<Eigen::Index>(i)] = hs[i] > 0 ? (out[2 + 2 * i].velocity - out[1 + 2 * i].velocity) / hs[i] : 0.0;
    u.gradient.push_back(g[static_cast<Eigen::Index>(i)]);
  }
  const double var = n ? g.dot(cov.covariance() * g) : 0.0;
  u.sigma = std::sqrt(std::max(0.0, var));
  return u;
}

}  // namespace wavecat
