#include "hydro/tandem_wake.hpp"

#include <cmath>

namespace wavecat {

namespace {

/// Velocity at Q induced by the straight vortex segment A -> B of circulation gamma (right-hand
/// rule about A -> B), with the vortex-lattice core: |r1 x r2|^2 + (rc |r0|)^2 in the
/// denominator. Points are (x, y, z); only the x and z components are accumulated (at the
/// mid-span point the y component of a symmetric wake cancels).
inline void segment(double ax, double ay, double az, double bx, double by, double bz, double qx,
                    double qz, double gamma, double rc2, double& u, double& w) {
  const double r1x = qx - ax, r1y = -ay, r1z = qz - az;
  const double r2x = qx - bx, r2y = -by, r2z = qz - bz;
  const double r0x = bx - ax, r0y = by - ay, r0z = bz - az;
  const double cx = r1y * r2z - r1z * r2y;
  const double cy = r1z * r2x - r1x * r2z;
  const double cz = r1x * r2y - r1y * r2x;
  const double r0sq = r0x * r0x + r0y * r0y + r0z * r0z;
  const double den = cx * cx + cy * cy + cz * cz + rc2 * r0sq;
  const double n1 = std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z);
  const double n2 = std::sqrt(r2x * r2x + r2y * r2y + r2z * r2z);
  if (den < 1e-300 || n1 < 1e-12 || n2 < 1e-12) return;
  const double dot = (r0x * r1x + r0y * r1y + r0z * r1z) / n1 - (r0x * r2x + r0y * r2y + r0z * r2z) / n2;
  const double k = gamma / (4.0 * M_PI * den) * dot;
  u += k * cx;
  w += k * cz;
}

}  // namespace

void TandemWake::update(double x_te, double z_te, double x_b, double z_b, double G) {
  xb_ = x_b;
  zb_ = z_b;
  Gb_ = G;
  if (!elements_.empty()) {
    const Element& last = elements_.back();
    const double dx = x_te - last.x, dz = z_te - last.z;
    if (dx * dx + dz * dz < p_.spacing * p_.spacing) return;
  }
  if (elements_.size() >= p_.max_elements) elements_.pop_front();
  elements_.push_back({x_te, z_te, G});
}

void TandemWake::prune(double x) {
  while (elements_.size() > 1 && elements_.front().x < x - 2.0 * p_.reach) elements_.pop_front();
}

void TandemWake::induced(double x, double z, double& u, double& w) const {
  u = 0.0;
  w = 0.0;
  const double h = 0.5 * p_.span, rc2 = p_.core_radius * p_.core_radius;
  const double reach2 = p_.reach * p_.reach;
  const std::size_t n = elements_.size();
  auto near = [&](double px, double pz) {
    const double dx = px - x, dz = pz - z;
    return dx * dx + dz * dz <= reach2;
  };
  for (std::size_t j = 0; j < n; ++j) {
    const Element& e = elements_[j];
    // The next point toward the foil and its circulation (the bound vortex after the newest).
    const double nx = j + 1 < n ? elements_[j + 1].x : xb_;
    const double nz = j + 1 < n ? elements_[j + 1].z : zb_;
    const double Gn = j + 1 < n ? elements_[j + 1].G : Gb_;
    if (!near(e.x, e.z) && !near(nx, nz)) continue;
    // Spanwise (shed) vortex at element j, along -y: newer side of ring j-1 (G_j) minus the
    // older side of ring j (G_{j+1}); the oldest element has no older ring.
    const double shed = (j > 0 ? e.G : 0.0) - Gn;
    segment(e.x, h, e.z, e.x, -h, e.z, x, z, shed, rc2, u, w);
    // Trailing legs of ring j (strength G_{j+1}): at y = -b/2 from the newer point to the older,
    // at y = +b/2 back.
    segment(nx, -h, nz, e.x, -h, e.z, x, z, Gn, rc2, u, w);
    segment(e.x, h, e.z, nx, h, nz, x, z, Gn, rc2, u, w);
  }
  // The bound vortex (lifting line) itself, along -y: always (it closes the rings).
  if (n > 0) segment(xb_, h, zb_, xb_, -h, zb_, x, z, Gb_, rc2, u, w);
}

}  // namespace wavecat
