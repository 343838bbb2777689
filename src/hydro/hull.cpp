#include "hydro/hull.hpp"

#include <algorithm>
#include <cmath>

namespace wavecat {

double waterline_factor(double x, double length, double p) {
  const double u = std::min(1.0, std::abs(2.0 * x / length));
  return 1.0 - (p == 2.0 ? u * u : std::pow(u, p));  // Wigley fast path
}

double section_girth(const SectionShape& s, double w, double h) {
  if (h <= 0.0 || w <= 0.0) return 0.0;
  h = std::min(h, s.depth);
  constexpr int N = 200;
  double girth = 0.0;
  double prev_b = 0.0, prev_z = 0.0;
  for (int i = 1; i <= N; ++i) {
    const double z = h * i / N;
    const double b = 0.5 * section_breadth(s, w, z);
    // (sqrt, not hypot: segments of centimetres cannot overflow, and glibc's hypot took half of
    // build_model's time)
    girth += std::sqrt((b - prev_b) * (b - prev_b) + (z - prev_z) * (z - prev_z));
    prev_b = b;
    prev_z = z;
  }
  return 2.0 * girth;  // both sides
}

double lewis_heave_coefficient(double H0, double sigma) {
  // Lewis conformal mapping coefficients a1, a3 from H0 and sigma (Journee & Massie 2001, eq. 6.52).
  const double r = (H0 - 1.0) / (H0 + 1.0);
  const double c1 = (3.0 + 4.0 * sigma / M_PI) + (1.0 - 4.0 * sigma / M_PI) * r * r;
  const double disc = std::max(0.0, 9.0 - 2.0 * c1);
  const double a3 = (-c1 + 3.0 + std::sqrt(disc)) / c1;
  const double a1 = r * (a3 + 1.0);
  const double num = (1.0 + a1) * (1.0 + a1) + 3.0 * a3 * a3;
  const double den = (1.0 + a1 + a3) * (1.0 + a1 + a3);
  return num / den;
}

double strip_heave_damping(double omega, double breadth, double draft, double rho, double g) {
  if (omega <= 0.0 || breadth <= 0.0) return 0.0;
  const double w2 = omega * omega;
  const double A = 2.0 * std::sin(std::min(0.5 * M_PI, w2 * breadth / (2.0 * g))) *
                   std::exp(-w2 * draft / g);
  return rho * g * g * A * A / (w2 * omega);
}

double ittc57_cf(double re) {
  const double l = std::log10(std::max(re, 1.0e5)) - 2.0;
  return 0.075 / (l * l);
}

}  // namespace wavecat
