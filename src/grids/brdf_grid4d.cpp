#include "grids/brdf_grid4d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <omp.h>

#include "integrate/vector_exp.h"
#include "model/geometry.h"
#include "parallel/stopwatch.h"
#include "parallel/threads.h"

namespace rb {

Axes4D uniform_axes_4d(double theta_step_deg, double phi_step_deg) {
  Axes4D axes;
  const int nt = static_cast<int>(std::ceil(90.0 / theta_step_deg - 1e-9));
  for (int i = 0; i < nt; ++i) axes.theta_deg.push_back(i * theta_step_deg);
  const int np = static_cast<int>(std::ceil(360.0 / phi_step_deg - 1e-9));
  for (int p = 0; p < np; ++p) axes.phi_deg.push_back(p * phi_step_deg);
  return axes;
}

namespace {

double cos_exact(double deg) { return deg == 90.0 ? 0.0 : std::cos(deg_to_rad(deg)); }
double sin_exact(double deg) { return deg == 90.0 ? 1.0 : std::sin(deg_to_rad(deg)); }

// Unit direction of polar angle theta and surface-frame azimuth phi (degrees).
Vec3 direction(double theta_deg, double phi_deg) {
  const double s = sin_exact(theta_deg), c = cos_exact(theta_deg);
  const double a = deg_to_rad(phi_deg);
  return {s * std::cos(a), s * std::sin(a), c};
}

// True if phi_deg is the uniform full circle k * 360 / n with n even: the lobe of phi_i + 180 is then the lobe of
// phi_i rotated by n/2 samples.
bool half_turn_symmetric_axis(const std::vector<double>& phi_deg) {
  const size_t n = phi_deg.size();
  if (n < 2 || n % 2 != 0) return false;
  for (size_t k = 0; k < n; ++k)
    if (std::abs(phi_deg[k] - 360.0 * k / n) > 1e-9) return false;
  return true;
}

// Which lobes (incidence azimuths phi_i) of a theta_i plane are computed and which are copies of others:
//   half turn (every slope distribution, w(-gamma) = w(gamma)): q(phi_i + 180, phi_o) = q(phi_i, phi_o - 180);
//   mirror (the anisotropic Gaussian about its texture axis, phi -> 2 phi0 - phi, which maps the phi axis onto
//   itself when 2 phi0 is a multiple of the step): q(2 phi0 - phi_i, phi_o) = q(phi_i, 2 phi0 - phi_o).
// With both, a quarter of the lobes (plus the ones on the mirror planes) is computed.
struct LobeCopy {
  size_t target, source;
};
// A computed lobe with the lobes copied from it: its mirror image first, then the half turns of both.
struct LobeOrbit {
  std::vector<size_t> lobes;  // the computed lobe first
  std::vector<LobeCopy> mirrored, half_turned;
};
struct LobeSymmetry {
  std::vector<LobeOrbit> orbits;
  size_t mirror_shift = 0;  // mirror(p) = (mirror_shift - p) mod n_phi
  bool mirror_used = false;
};

LobeSymmetry lobe_symmetry(const EmbrechtsModel& model, const std::vector<double>& phi_deg) {
  LobeSymmetry sym;
  const size_t np = phi_deg.size();
  const bool half_turn = half_turn_symmetric_axis(phi_deg);
  if (half_turn) {
    // Mirror planes: the anisotropic Gaussian (an isotropic one has them too, at phi0 = 0).
    double phi0_deg = 0.0;
    bool has_mirror = false;
    if (const std::optional<double> axis = model.slopes().mirror_axis()) {
      phi0_deg = rad_to_deg(*axis);
      has_mirror = true;
    }
    const double steps = 2.0 * phi0_deg / (360.0 / np);
    if (has_mirror && std::abs(steps - std::round(steps)) < 1e-9) {
      const long m = static_cast<long>(std::round(steps)) % static_cast<long>(np);
      sym.mirror_shift = static_cast<size_t>(m < 0 ? m + static_cast<long>(np) : m);
      sym.mirror_used = true;
    }
  }
  std::vector<char> assigned(np, 0);
  for (size_t j = 0; j < np; ++j) {
    if (assigned[j]) continue;
    assigned[j] = 1;
    LobeOrbit orbit;
    orbit.lobes.push_back(j);
    size_t mj = j;
    if (sym.mirror_used) {
      mj = (sym.mirror_shift + np - j) % np;
      if (!assigned[mj]) {
        assigned[mj] = 1;
        orbit.mirrored.push_back({mj, j});
        orbit.lobes.push_back(mj);
      }
    }
    if (half_turn) {
      for (size_t from : {j, mj}) {
        const size_t h = (from + np / 2) % np;
        if (!assigned[h]) {
          assigned[h] = 1;
          orbit.half_turned.push_back({h, from});
          orbit.lobes.push_back(h);
        }
      }
    }
    sym.orbits.push_back(std::move(orbit));
  }
  return sym;
}

// The lobes of a plane in blocks that fit the memory budget: whole orbits, at most max_lobes lobes per block
// unless one orbit is larger; lobes ascending within a block (one block: 0 .. n_phi - 1, the plane in its
// natural order).
struct LobeBlock {
  std::vector<size_t> lobes;     // phi_i indices, ascending: the order of the block's arrays
  std::vector<size_t> local;     // position in the block's arrays of every phi_i index of the block (n_phi)
  std::vector<size_t> computed;  // lobes computed here
  std::vector<LobeCopy> mirrored, half_turned;  // copies within the block (global phi_i indices)
};

std::vector<LobeBlock> lobe_blocks(const LobeSymmetry& sym, size_t np, size_t max_lobes) {
  std::vector<LobeBlock> blocks(1);
  for (const LobeOrbit& orbit : sym.orbits) {
    LobeBlock* into = &blocks.back();
    if (!into->lobes.empty() && into->lobes.size() + orbit.lobes.size() > max_lobes) into = &blocks.emplace_back();
    into->computed.push_back(orbit.lobes.front());
    into->lobes.insert(into->lobes.end(), orbit.lobes.begin(), orbit.lobes.end());
    into->mirrored.insert(into->mirrored.end(), orbit.mirrored.begin(), orbit.mirrored.end());
    into->half_turned.insert(into->half_turned.end(), orbit.half_turned.begin(), orbit.half_turned.end());
  }
  for (LobeBlock& b : blocks) {
    std::sort(b.lobes.begin(), b.lobes.end());
    b.local.assign(np, 0);
    for (size_t k = 0; k < b.lobes.size(); ++k) b.local[b.lobes[k]] = k;
  }
  return blocks;
}

// The parameters of the fast kernel: an (an)isotropic Gaussian, real index, a Smith-form combination that
// eq. (4)'s K-weighted sum covers.
struct FastGaussian {
  double sx2, sy2, norm;  // s_x^2, s_y^2, s_x s_y / pi
  double cos0, sin0;      // texture orientation
};

std::optional<FastGaussian> fast_gaussian(const EmbrechtsModel& model) {
  const auto c = model.params().shadowing;
  if (model.params().ior.k != 0.0 || model.params().ior.n == 1.0) return std::nullopt;
  if (c != ShadowingCombination::embrechts_eq4 && c != ShadowingCombination::smith_uncorrelated) return std::nullopt;
  const std::optional<GaussianSlopeForm> f = model.slopes().gaussian_form();
  if (!f) return std::nullopt;
  if (!f->oriented) return FastGaussian{f->s_x * f->s_x, f->s_x * f->s_x, f->s_x * f->s_x * kInvPi, 1.0, 0.0};
  return FastGaussian{f->s_x * f->s_x, f->s_y * f->s_y, f->s_x * f->s_y * kInvPi, std::cos(f->orientation),
                      std::sin(f->orientation)};
}

// One row (fixed theta_i, phi_i, theta_o) over phi_o of the rough term for Gaussian slopes with texture axes
// (u, v): the formula of EmbrechtsModel::rough with D(m) = (s_x s_y / pi) exp(-(s_x^2 g_u^2 + s_y^2 g_v^2))
// / cos^4(alpha), g = h_xy / h_z, everything that depends on fewer than all four angles hoisted out. Branch-free
// (selects, no early exits) so that GCC vectorises the loop.
//   iu, iv: the texture-frame horizontal components of w_i; ou, ov: those of the unit horizontal vector of w_o
//   (times s2 inside); d1 = cos1 (1 + Lambda1), d2[p] likewise for w_o; k[p] = K(phi) of eq. (4) (1 for C1 C2).
struct RowIn {
  double iu, iv, c1, s2, c2, d1, amp, sx2, sy2, n;
  const double *ou, *ov, *d2, *k, *vol_o;
  double vol_i;
};

void rough_row_anisotropic(const RowIn& in, size_t np, double* rough, double* volume, double* q) {
  const double hz = in.c1 + in.c2, inv_hz2 = 1.0 / (hz * hz), hz2 = hz * hz;
  const double n2 = in.n * in.n, nm1 = (in.n - 1.0) * (in.n + 1.0);
  const double iu = in.iu, iv = in.iv, s2 = in.s2, c1 = in.c1, c2 = in.c2, d1 = in.d1, amp = in.amp;
  const double sx2 = in.sx2, sy2 = in.sy2, vol_i = in.vol_i;
  const double* ou = in.ou;
  const double* ov = in.ov;
  const double* d2a = in.d2;
  const double* ka = in.k;
  const double* vo = in.vol_o;
#pragma omp simd
  for (size_t p = 0; p < np; ++p) {
    const double hu = iu + s2 * ou[p], hv = iv + s2 * ov[p];
    const double hu2 = hu * hu, hv2 = hv * hv;
    // Facets with exponent > 700 are too steep to exist: clamping leaves D < 1e-290 (times (1 + tan^2)^2 <=
    // (1 + 4 / hz^2)^2, hz >= 1e-3 by the caller), zero for every purpose, and keeps exp in range.
    const double e_raw = (sx2 * hu2 + sy2 * hv2) * inv_hz2;
    const double e = e_raw > 700.0 ? 700.0 : e_raw;
    const double u = 1.0 + (hu2 + hv2) * inv_hz2;  // 1 / cos^2(alpha)
    const double d = exp_vectorisable(-e) * (u * u);
    // Fresnel (unpolarised, real n) at cos(delta_i) = |h| / 2, one division (see brdf_grid.cpp).
    const double c = 0.5 * std::sqrt(hu2 + hv2 + hz2);
    const double w = std::sqrt(nm1 + c * c);
    const double a1 = c - w, a2 = c + w, b1 = n2 * c - w, b2 = n2 * c + w;
    const double f = 0.5 * (a1 * a1 * b2 * b2 + b1 * b1 * a2 * a2) / (a2 * a2 * b2 * b2);
    // Eq. (4) over cos1 cos2: K / (d1 d2) + (1 - K) min(C1, C2) / (cos1 cos2); the smaller C is the one with the
    // larger d_a cos_b, so min(C1, C2) / (cos1 cos2) = 1 / max(d1 cos2, d2 cos1).
    const double d2 = d2a[p], k = ka[p];
    const double x = d1 * c2, y = d2 * c1;
    const double g = k / (d1 * d2) + (1.0 - k) / (x > y ? x : y);
    const double r = amp * f * g * d;
    const double v = vol_i * vo[p];
    rough[p] = r;
    volume[p] = v;
    q[p] = r + v;
  }
}

}  // namespace

RhoSurfOnAxes rho_surf_on_axes(const EmbrechtsModel& model, const Axes4D& axes, double tolerance, int threads) {
  const size_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  RhoSurfOnAxes out;
  out.rho.resize(nt * np);
  // Canonical azimuth of each grid azimuth: reduced by the half turn (every distribution) and, for the
  // anisotropic Gaussian, mirrored about its texture axes; equal keys share one integral.
  const std::optional<GaussianSlopeForm> form = model.slopes().gaussian_form();
  const bool aniso = form && form->oriented;  // mirror-symmetric about its texture axes
  const bool isotropic = model.slopes().is_isotropic();
  const double phi0 = aniso ? form->orientation : 0.0;
  auto canonical = [&](double phi_deg) {
    if (isotropic) return 0.0;
    double a = std::fmod(deg_to_rad(phi_deg) - phi0, kPi);
    if (a < 0) a += kPi;  // [0, pi)
    if (aniso) a = std::min(a, kPi - a);  // mirror: [0, pi/2]
    return std::round(a * 1e9) / 1e9;
  };
  std::map<double, size_t> key_index;
  std::vector<double> key_phi;  // a representative azimuth (radians, surface frame) per key
  std::vector<size_t> slot(np);
  for (size_t p = 0; p < np; ++p) {
    const double key = canonical(axes.phi_deg[p]);
    auto [it, inserted] = key_index.emplace(key, key_phi.size());
    if (inserted) key_phi.push_back(deg_to_rad(axes.phi_deg[p]));
    slot[p] = it->second;
  }
  const size_t nk = key_phi.size();
  std::vector<double> rough(nt * nk);
  RoughAlbedoOptions opt;
  opt.tolerance = tolerance;
  const int nthreads = resolve_threads(threads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (long idx = 0; idx < static_cast<long>(nt * nk); ++idx) {
    const size_t t = static_cast<size_t>(idx) / nk, k = static_cast<size_t>(idx) % nk;
    // At normal incidence every azimuth is the same direction.
    if (axes.theta_deg[t] == 0.0 && k > 0) continue;
    rough[idx] = rough_albedo(model, deg_to_rad(axes.theta_deg[t]), key_phi[k], opt);
  }
  for (size_t t = 0; t < nt; ++t) {
    const double spec = model.specular_albedo(cos_exact(axes.theta_deg[t]));
    for (size_t p = 0; p < np; ++p) {
      const size_t k = axes.theta_deg[t] == 0.0 ? 0 : slot[p];
      out.rho[t * np + p] = spec + rough[t * nk + k];
    }
  }
  out.evaluations = nt * nk;
  return out;
}

RhoSurfOnAxes rho_surf_on_axes(const RhoSurfTable& table, const Axes4D& axes) {
  const size_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  RhoSurfOnAxes out;
  out.rho.resize(nt * np);
  for (size_t t = 0; t < nt; ++t)
    for (size_t p = 0; p < np; ++p) out.rho[t * np + p] = table.at(direction(axes.theta_deg[t], axes.phi_deg[p]));
  return out;
}

namespace {

// What the cells of every theta_i plane share: per-direction and per-azimuth tables on the axes, the lobe
// symmetry and its blocks, and the plane buffers of one block.
class PlaneComputer {
 public:
  PlaneComputer(const EmbrechtsModel& model, const Axes4D& axes, const RhoSurfOnAxes& rho, bool force_general,
                std::size_t max_block_bytes, int nthreads)
      : model_(model), axes_(axes), nt_(axes.theta_deg.size()), np_(axes.phi_deg.size()), lobe_(nt_ * np_),
        nthreads_(nthreads) {
    direction_tables(rho);
    fast_ = force_general ? std::nullopt : fast_gaussian(model);
    azimuth_tables();
    sym_ = lobe_symmetry(model, axes.phi_deg);
    blocks_ = lobe_blocks(sym_, np_, max_block_bytes / (3 * lobe_ * sizeof(double)));
    size_t block_lobes = 0;
    for (const LobeBlock& b : blocks_) block_lobes = std::max(block_lobes, b.lobes.size());
    rough_.resize(block_lobes * lobe_);
    volume_.resize(block_lobes * lobe_);
    q_.resize(block_lobes * lobe_);
    spec_.resize(np_);
    amp_ = fast_ ? 0.25 * model.rough_amplitude() * fast_->norm : 0.0;
  }

  bool fast_kernel() const { return fast_.has_value(); }
  const LobeSymmetry& symmetry() const { return sym_; }
  std::size_t block_count() const { return blocks_.size(); }

  // The specular albedo of theta_i plane i, for every phi_i.
  void start_plane(size_t i) {
    std::fill(spec_.begin(), spec_.end(), model_.specular_albedo(cos_exact(axes_.theta_deg[i])));
  }

  // Block b of plane i: its computed lobes, then the copies.
  void compute_block(size_t i, size_t b) {
    const LobeBlock& block = blocks_[b];
    const size_t nj = block.computed.size();
#pragma omp parallel for schedule(dynamic, 4) num_threads(nthreads_)
    for (long row = 0; row < static_cast<long>(nj * nt_); ++row) {
      const size_t j = block.computed[static_cast<size_t>(row) / nt_], o = static_cast<size_t>(row) % nt_;
      compute_row(i, j, o, block.local[j] * lobe_ + o * np_);
    }
    copy_lobes(block);
  }

  // The plane view of block b of plane i for the sink (valid until the next compute_block).
  Plane4D plane(size_t i, size_t b) const {
    const LobeBlock& block = blocks_[b];
    Plane4D pl;
    pl.theta_i_index = i;
    pl.lobes = block.lobes.data();
    pl.n_lobes = block.lobes.size();
    pl.last_of_plane = b + 1 == blocks_.size();
    pl.rough = rough_.data();
    pl.volume = volume_.data();
    pl.q = q_.data();
    pl.specular_albedo = spec_.data();
    return pl;
  }

 private:
  // Per direction on the axes [t * np + p]: masking, d = cos (1 + Lambda) and the volume factor
  // sqrt(alpha_v / pi) (1 - rho_surf).
  void direction_tables(const RhoSurfOnAxes& rho) {
    dv_.resize(nt_ * np_);
    volf_.resize(nt_ * np_);
    mask_.resize(nt_ * np_);
    dir_.resize(nt_ * np_);
    const double root = std::sqrt(model_.volume_amplitude());
    for (size_t t = 0; t < nt_; ++t)
      for (size_t p = 0; p < np_; ++p) {
        dir_[t * np_ + p] = direction(axes_.theta_deg[t], axes_.phi_deg[p]);
        const Masking m = model_.slopes().masking(dir_[t * np_ + p]);
        mask_[t * np_ + p] = m;
        dv_[t * np_ + p] = m.cos_theta + m.cos_lambda;
        volf_[t * np_ + p] = root * (1.0 - rho.rho[t * np_ + p]);
      }
  }

  // K(phi) of eq. (4) for each (phi_i, phi_o), with cos(phi) = -cos(phi_o - phi_i) (the model azimuth is the
  // angle between w_o and the mirror of w_i); a row of ones for directions along the normal and for C1 C2. And
  // the texture-frame unit azimuth vectors.
  void azimuth_tables() {
    const bool eq4 = model_.params().shadowing == ShadowingCombination::embrechts_eq4;
    kmat_.resize(np_ * np_);
    ones_.assign(np_, 1.0);
    for (size_t j = 0; j < np_; ++j)
      for (size_t p = 0; p < np_; ++p)
        kmat_[j * np_ + p] = eq4 ? k_factor_eq4(-std::cos(deg_to_rad(axes_.phi_deg[p] - axes_.phi_deg[j]))) : 1.0;
    au_.resize(np_);
    av_.resize(np_);
    const double c0 = fast_ ? fast_->cos0 : 1.0, s0 = fast_ ? fast_->sin0 : 0.0;
    for (size_t p = 0; p < np_; ++p) {
      const double a = deg_to_rad(axes_.phi_deg[p]);
      const double cx = std::cos(a), sy = std::sin(a);
      au_[p] = c0 * cx + s0 * sy;
      av_[p] = -s0 * cx + c0 * sy;
    }
  }

  // Row (theta_i[i], phi_i[j], theta_o[o]) over phi_o into the buffers at `off`: the vectorised row of the fast
  // kernel, or EmbrechtsModel::rough per cell.
  void compute_row(size_t i, size_t j, size_t o, size_t off) {
    const double c1 = cos_exact(axes_.theta_deg[i]), s1 = sin_exact(axes_.theta_deg[i]);
    const double c2 = cos_exact(axes_.theta_deg[o]), s2 = sin_exact(axes_.theta_deg[o]);
    const size_t di = i * np_ + j;
    if (fast_ && c1 + c2 > 1e-3) {
      RowIn in;
      in.iu = s1 * au_[j];
      in.iv = s1 * av_[j];
      in.c1 = c1;
      in.s2 = s2;
      in.c2 = c2;
      in.d1 = dv_[di];
      in.amp = amp_;
      in.sx2 = fast_->sx2;
      in.sy2 = fast_->sy2;
      in.n = model_.params().ior.n;
      in.ou = au_.data();
      in.ov = av_.data();
      in.d2 = &dv_[o * np_];
      in.k = (s1 == 0.0 || s2 == 0.0) ? ones_.data() : &kmat_[j * np_];
      in.vol_o = &volf_[o * np_];
      in.vol_i = volf_[di];
      rough_row_anisotropic(in, np_, &rough_[off], &volume_[off], &q_[off]);
      apply_volume_lobe(di, o, off);
      return;
    }
    const Vec3 w_i = direction(axes_.theta_deg[i], axes_.phi_deg[j]);
    for (size_t p = 0; p < np_; ++p) {
      const Vec3 w_o = direction(axes_.theta_deg[o], axes_.phi_deg[p]);
      const double r = model_.rough(w_i, w_o, mask_[di], mask_[o * np_ + p]);
      const double v = volf_[di] * volf_[o * np_ + p];
      rough_[off + p] = r;
      volume_[off + p] = v;
      q_[off + p] = r + v;
    }
    apply_volume_lobe(di, o, off);
  }

  // The rows above hold the volume term's rho_surf factors; a lobe other than the Lambertian multiplies them by
  // L(w_i, w_o) (model/volume_lobe.h).
  void apply_volume_lobe(size_t di, size_t o, size_t off) {
    const VolumeLobe& lobe = model_.volume_lobe();
    if (lobe.is_lambertian()) return;
    for (size_t p = 0; p < np_; ++p) {
      volume_[off + p] *= lobe.factor(dir_[di], dir_[o * np_ + p]);
      q_[off + p] = rough_[off + p] + volume_[off + p];
    }
  }

  // The other lobes of the block are copies (lobe_symmetry): mirrored lobes first (their sources are computed
  // ones), then the half turns (whose sources may be mirrored lobes).
  void copy_lobes(const LobeBlock& block) {
    for (const auto* copies : {&block.mirrored, &block.half_turned}) {
      const bool mirror = copies == &block.mirrored;
#pragma omp parallel for schedule(static) num_threads(nthreads_)
      for (long row = 0; row < static_cast<long>(copies->size() * nt_); ++row) {
        const LobeCopy& c = (*copies)[static_cast<size_t>(row) / nt_];
        const size_t o = static_cast<size_t>(row) % nt_;
        const size_t src = block.local[c.source] * lobe_ + o * np_, dst = block.local[c.target] * lobe_ + o * np_;
        for (size_t p = 0; p < np_; ++p) {
          const size_t ps = mirror ? (sym_.mirror_shift + np_ - p) % np_ : (p + np_ / 2) % np_;
          rough_[dst + p] = rough_[src + ps];
          volume_[dst + p] = volume_[src + ps];
          q_[dst + p] = q_[src + ps];
        }
      }
    }
  }

  const EmbrechtsModel& model_;
  const Axes4D& axes_;
  size_t nt_, np_, lobe_;
  int nthreads_;
  std::optional<FastGaussian> fast_;
  double amp_ = 0.0;  // rough amplitude s_x s_y / (4 pi) of the fast kernel
  std::vector<double> dv_, volf_, kmat_, ones_, au_, av_;
  std::vector<Vec3> dir_;  // unit direction of every (theta, phi) of the axes
  std::vector<Masking> mask_;
  LobeSymmetry sym_;
  std::vector<LobeBlock> blocks_;
  std::vector<double> rough_, volume_, q_, spec_;
};

}  // namespace

Grid4DStats compute_brdf_grid4d(const EmbrechtsModel& model, const Axes4D& axes, double tolerance, int threads,
                                const std::function<void(const Plane4D&)>& sink,
                                const std::function<void(double)>& progress, bool force_general,
                                const RhoSurfOnAxes* rho_in, const std::function<bool(std::size_t)>& skip_plane,
                                std::size_t max_block_bytes) {
  Grid4DStats stats;
  const size_t nt = axes.theta_deg.size();
  const int nthreads = resolve_threads(threads);

  auto t0 = std::chrono::steady_clock::now();
  RhoSurfOnAxes rho_local;
  if (!rho_in) rho_local = rho_surf_on_axes(model, axes, tolerance, nthreads);
  const RhoSurfOnAxes& rho = rho_in ? *rho_in : rho_local;
  stats.rho_seconds = seconds_since(t0);
  stats.rho_evaluations = rho.evaluations;

  PlaneComputer planes(model, axes, rho, force_general, max_block_bytes, nthreads);
  stats.fast_kernel = planes.fast_kernel();
  stats.lobes_computed = planes.symmetry().orbits.size();
  stats.mirror_used = planes.symmetry().mirror_used;
  stats.blocks_per_plane = planes.block_count();

  for (size_t i = 0; i < nt; ++i) {
    if (skip_plane && skip_plane(i)) continue;
    planes.start_plane(i);
    for (size_t b = 0; b < planes.block_count(); ++b) {
      t0 = std::chrono::steady_clock::now();
      planes.compute_block(i, b);
      stats.compute_seconds += seconds_since(t0);
      t0 = std::chrono::steady_clock::now();
      sink(planes.plane(i, b));
      stats.sink_seconds += seconds_since(t0);
    }
    if (progress) progress(static_cast<double>(i + 1) / nt);
  }
  return stats;
}

}  // namespace rb
