#pragma once
// Dense 4D BRDF grid q(theta_i, phi_i, theta_o, phi_o) (sr^-1) of the first-order model for slopes that are not
// isotropic: q = rough + volume of eq. (1), the coherent lobe kept as its albedo per theta_i. theta is the polar
// angle in [0, 90), phi the azimuth of the direction itself in the surface frame in [0, 360) (the frame of
// AnisotropicGaussianSlopes::orientation), uniform steps, the same axes for both directions. The grid goes to a sink
// one theta_i plane (or block of its lobes) at a time, never held whole; every cell depends on its own angles only,
// so the result is bit-identical for any thread count. Layout, symmetries, streaming, measurements: docs/grid4d.md.
#include <cstddef>
#include <functional>
#include <vector>

#include "integrate/rho_surf.h"
#include "model/embrechts.h"

namespace rb {

struct Axes4D {
  std::vector<double> theta_deg;  // polar angles, both directions, strictly increasing in [0, 90]
  std::vector<double> phi_deg;    // azimuths, both directions, strictly increasing in [0, 360)
  std::size_t cells() const {
    const std::size_t a = theta_deg.size() * phi_deg.size();
    return a * a;
  }
  std::size_t plane_cells() const { return phi_deg.size() * theta_deg.size() * phi_deg.size(); }
};

// theta in [0, 90) with the given step (2 -> 45 values), phi in [0, 360) (2 -> 180 values).
Axes4D uniform_axes_4d(double theta_step_deg, double phi_step_deg);

// rho_surf(theta, phi) on every (theta, phi) of the axes, row-major [t * n_phi + p]. Distinct values are computed
// once (symmetries above), in parallel over threads (<= 0: OpenMP's default).
struct RhoSurfOnAxes {
  std::vector<double> rho;  // rho_surf, including the coherent part
  std::size_t evaluations = 0;  // distinct rough-albedo integrals computed
  double at(std::size_t t, std::size_t p, std::size_t n_phi) const { return rho[t * n_phi + p]; }
};
RhoSurfOnAxes rho_surf_on_axes(const EmbrechtsModel& model, const Axes4D& axes, double tolerance, int threads);
// The same from a RhoSurfTable (interpolated, error within the table's tolerance; no integral computed): what
// the 4D job uses when the r-tables have already built the table (volume term present).
RhoSurfOnAxes rho_surf_on_axes(const RhoSurfTable& table, const Axes4D& axes);

// One theta_i plane of the grid, or a block of its lobes: [(k * n_theta + o) * n_phi + p] for (phi_i[lobes[k]],
// theta_o[o], phi_o[p]), sr^-1, k < n_lobes, lobes ascending. A plane whose three terms in double fit the block
// budget comes whole (lobes = 0 .. n_phi - 1); a larger one in blocks of whole lobes, the last with last_of_plane.
struct Plane4D {
  std::size_t theta_i_index = 0;
  const std::size_t* lobes = nullptr;  // phi_i indices of the lobes in the arrays
  std::size_t n_lobes = 0;
  bool last_of_plane = true;
  const double* rough = nullptr;
  const double* volume = nullptr;
  const double* q = nullptr;
  // Second order (grids/grid_second_order.h), included in q; null when the grid has none.
  const double* second_order = nullptr;
  const double* second_order_stderr = nullptr;
  const double* specular_albedo = nullptr;  // per phi_i: alpha_s rho_s(theta_i) (independent of phi_i)
  // With second order: the largest standard error of the term relative to the first-order q over the block.
  double second_order_worst_relative_std_error = 0;
};

struct Grid4DStats {
  double compute_seconds = 0;  // time in the kernel (sum over planes, wall clock)
  double sink_seconds = 0;     // time in the sink (writing)
  double rho_seconds = 0;      // rho_surf on the axes
  std::size_t rho_evaluations = 0;
  bool fast_kernel = false;    // the vectorised anisotropic-Gaussian kernel ran (real index, eq. (4) or C1 C2)
  std::size_t lobes_computed = 0;  // lobes (phi_i) per plane computed; the others are symmetric copies
  bool mirror_used = false;        // the texture mirror plane served (see the symmetry note above)
  std::size_t blocks_per_plane = 1;  // lobe blocks per theta_i plane (the memory budget)
};

// Budget for the plane buffers (rough, volume, q in double) of one block of lobes: with the writer's two sets of
// encoded chunks (io_out/brdf4d_file.h) the 4D job's peak memory stays near 400 MiB for any grid size.
inline constexpr std::size_t kGrid4DBlockBytes = std::size_t{192} << 20;

// Computes the grid plane by plane and calls sink(plane) from the calling thread after each theta_i plane, or each
// block of its lobes (in increasing theta_i; the pointers are valid during the call only). force_general = true uses
// EmbrechtsModel::rough for every cell (for tests of the fast kernel). rho (optional) is a precomputed rho_surf
// on the same axes; otherwise it is computed with `tolerance`. skip_plane (optional): planes i with
// skip_plane(i) true are neither computed nor handed to the sink (a resumed run, docs/checkpoints.md); the others
// are exactly as without it.
Grid4DStats compute_brdf_grid4d(const EmbrechtsModel& model, const Axes4D& axes, double tolerance, int threads,
                                const std::function<void(const Plane4D&)>& sink,
                                const std::function<void(double)>& progress = {}, bool force_general = false,
                                const RhoSurfOnAxes* rho = nullptr,
                                const std::function<bool(std::size_t)>& skip_plane = {},
                                std::size_t max_block_bytes = kGrid4DBlockBytes);

}  // namespace rb
