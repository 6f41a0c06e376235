#pragma once
// rho_surf(theta1), the directional albedo of the first two terms of eq. (1) (docs/conventions.md):
//   rho_surf(theta1) = alpha_s rho_s(theta1) + integral over the hemisphere of q_rough cos(theta2) d(omega2),
// which the volume term of eq. (1) needs at both directions. rough_albedo integrates the rough part in slope space to
// a relative tolerance, for every slope distribution (anisotropic slopes also depend on the incidence azimuth);
// RhoSurfTable caches rho_surf with a controlled interpolation error. Design and measurements: docs/numerics.md,
// "rho_surf quadrature" and "rho_surf cache".
#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "model/embrechts.h"

#include "parallel/ranks.h"

namespace rb {

struct RoughAlbedoOptions {
  double tolerance = 1e-6;  // relative target for the integral (absolute floor 1e-5 * tolerance)
  // Azimuth rule per smooth piece: n > 0 is n-point Gauss-Legendre; 0 chooses (isotropic slopes) 10 points for
  // tolerance >= 1e-7, 12 for >= 1e-8 and adaptive Gauss-Kronrod beyond (anisotropic: always adaptive); -1 forces
  // adaptive.
  int psi_order = 0;
  int radial_order = 0;     // 0: from the tolerance; n > 0: n-point Gauss-Legendre per radial piece
  // Gaussian slopes with a real index and eq. (4) or C1 C2 use the vectorised integrand of
  // integrate/rough_albedo_gaussian_kernel.h (equal to rounding); true forces the general per-node integrand
  // EmbrechtsModel::rough_albedo_integrand, the reference the tests compare with.
  bool force_general = false;
  // Diagnostics: if set, the number of slope-space nodes of the radial rules is added to *node_count (both paths;
  // not synchronised: one integral at a time).
  std::size_t* node_count = nullptr;
};

// Directional albedo of the rough term alone for incidence angle theta1 in [0, pi/2] (limit at pi/2), incidence
// azimuth 0 (w_i in the plane xz; for isotropic slopes every azimuth gives the same value).
double rough_albedo(const EmbrechtsModel& model, double theta1, const RoughAlbedoOptions& options = {});
// The same for incidence azimuth phi1 (radians, surface frame): what anisotropic slopes need.
double rough_albedo(const EmbrechtsModel& model, double theta1, double phi1, const RoughAlbedoOptions& options);
// The same for a unit incidence direction w_i (w_i.z >= 0).
double rough_albedo(const EmbrechtsModel& model, Vec3 w_i, const RoughAlbedoOptions& options = {});

// One node of the fixed rule of rough_albedo: the facet slope gamma = (gx, gy) and its weight, such that
//   rough_albedo = sum over the nodes of weight * w(gamma) * EmbrechtsModel::rough_albedo_integrand(w_i, m_i, gamma).
struct SlopeNode {
  double gx = 0, gy = 0, weight = 0;
};
// The nodes of rough_albedo's rule for isotropic slopes at incidence theta1 (azimuth 0), with options.psi_order > 0
// and options.radial_order > 0 (a fixed rule; throws std::invalid_argument otherwise). The rule depends on the
// distribution only through its break points, slope scale and cap: a caller that integrates many densities with
// the same breaks (the fit's tabulated densities on fixed knots) takes the nodes of one of them and sums with each,
// so that its integrals are smooth functions of the density values.
std::vector<SlopeNode> rough_albedo_nodes(const EmbrechtsModel& model, double theta1, const RoughAlbedoOptions& options);

// rho_surf(theta) cached on [0, pi/2] as a piecewise Chebyshev interpolant of the rough albedo (the coherent part
// alpha_s rho_s(theta) is added exactly), panels bisected until their series' tail is below the tolerance relative
// to max(rho_surf, 1e-3): the interpolant's error is controlled, not assumed. Anisotropic slopes get a 2D table:
// theta tables at 8 to 64 incidence azimuths per band of theta, trigonometric interpolation in phi (period pi),
// validated against check tables at midpoints to 0.5 tolerance (azimuth_error()); operator()(theta) of a 2D table
// is rho_surf(theta, phi = 0). The table does not depend on the thread count (docs/numerics.md, "rho_surf cache").
class RhoSurfTable {
 public:
  RhoSurfTable() = default;
  // threads <= 0: all cores (the albedo integrals are independent; the table does not depend on the count).
  // `ranks` (parallel/ranks.h): the processes that share the integrals while the table is built (collective then;
  // null: this one alone); every rank gets the same table.
  RhoSurfTable(const EmbrechtsModel& model, double tolerance = 1e-6, int threads = 0, const RankGroup* ranks = nullptr);

  // rho_surf at polar angle theta (radians, clamped to [0, pi/2]).
  double operator()(double theta) const { return specular_(theta) + rough(theta); }
  // rho_surf at polar angle theta and incidence azimuth phi (surface frame); = operator()(theta) if isotropic.
  double operator()(double theta, double phi) const;
  // rho_surf for a unit direction w (w.z >= 0).
  double at(Vec3 w) const;
  // The rough (incoherent) part alone.
  double rough(double theta) const;
  // True for anisotropic slopes (a 2D table); then use at(w) or operator()(theta, phi).
  bool depends_on_azimuth() const { return !azimuth_bands_.empty(); }
  // Azimuths of the interpolant (over one period) in the band of theta that needs the most.
  int azimuth_count() const;
  double azimuth_error() const { return azimuth_error_; }

  int panel_count() const { return static_cast<int>(panels_.size()); }
  int evaluations() const { return evaluations_; }
  double tolerance() const { return tolerance_; }

  static constexpr int kDegree = 16;  // highest degree per panel: a panel is fitted at kDegree / 2, raised if needed

 private:
  struct Panel {
    double a, b;
    int degree;  // kDegree / 2 or kDegree
    double coeffs[kDegree + 1];
  };
  class AzimuthRefinement;  // builds the 2D table of anisotropic slopes (rho_surf.cpp)
  double specular_(double theta) const;
  // Panels are accepted when their last Chebyshev coefficients are below tail_fraction * tolerance * scale.
  // The first panels are [0, 45], then halving towards 90 deg, unless initial_breaks_deg (increasing, from 0 to
  // 90) is given.
  void build_panels(const std::function<double(double)>& albedo, std::vector<Panel>& panels,
                    double tail_fraction = 0.05, const std::vector<double>& initial_breaks_deg = {});
  // The same for several tables at once (the azimuths of the 2D table), refined in common rounds.
  // initial_breaks[t]: table t's initial panel breaks (degrees, increasing); empty for the default.
  void build_panels_batch(const std::vector<std::function<double(double)>>& albedos,
                          std::vector<std::vector<Panel>>& panels, double tail_fraction,
                          const std::vector<std::vector<double>>& initial_breaks);
  static constexpr double kTailFraction2D = 0.25, kQuadratureFraction2D = 0.3;  // anisotropic tables
  static double rough_from(const std::vector<Panel>& panels, double theta);
  static double interpolate_azimuth(const std::vector<std::pair<double, std::vector<Panel>>>& tables, double theta,
                                    double phi);
  std::vector<Panel> panels_;
  int threads_ = 0;
  const RankGroup* ranks_ = nullptr;  // while the constructor runs
  void build(const EmbrechtsModel& model);
  // Anisotropic only: bands of theta (upper end in radians, increasing) with their (phi_j, theta table) sets.
  std::vector<std::pair<double, std::vector<std::pair<double, std::vector<Panel>>>>> azimuth_bands_;
  const std::vector<std::pair<double, std::vector<Panel>>>& band_tables(double theta) const;
  double azimuth_error_ = 0.0;
  double alpha_s_ = 0.0;
  RefractiveIndex ior_;
  double tolerance_ = 1e-6;
  int evaluations_ = 0;
};

}  // namespace rb
