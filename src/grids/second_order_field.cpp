#include "grids/second_order_field.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "grids/second_order_cells.h"
#include "model/geometry.h"
#include "parallel/shared_map.h"
#include "parallel/stopwatch.h"
#include "parallel/threads.h"

namespace rb {

std::size_t SecondOrderFieldAxes::nodes() const {
  const std::size_t nt = theta_deg.size(), np = phi_deg.size();
  return isotropic ? nt * nt * np : nt * np * nt * np;
}

std::size_t SecondOrderFieldAxes::index(std::size_t ti, std::size_t pi, std::size_t to, std::size_t po) const {
  const std::size_t nt = theta_deg.size(), np = phi_deg.size();
  return isotropic ? (ti * nt + to) * np + po : ((ti * np + pi) * nt + to) * np + po;
}

SecondOrderFieldAxes second_order_field_axes(int level, double theta_max_deg, bool isotropic) {
  SecondOrderFieldAxes a;
  a.level = level;
  a.isotropic = isotropic;
  const int steps = 4 << level;
  for (int k = 0; k <= steps; ++k) a.theta_deg.push_back(theta_max_deg * k / steps);
  if (isotropic) {
    for (int k = 0; k <= steps; ++k) a.phi_deg.push_back(180.0 * k / steps);
  } else {
    for (int k = 0; k < 2 * steps; ++k) a.phi_deg.push_back(360.0 * k / (2 * steps));
  }
  return a;
}

SecondOrderFieldLimits second_order_field_limits(double theta_max_deg, double theta_step_deg, double phi_step_deg,
                                                 bool isotropic, std::size_t max_nodes) {
  SecondOrderFieldLimits limits;
  limits.theta_max_deg = theta_max_deg;
  limits.min_level = 1;
  limits.max_level = 1;
  for (int level = 2; level < 12; ++level) {
    const SecondOrderFieldAxes a = second_order_field_axes(level, theta_max_deg, isotropic);
    const double theta_step = theta_max_deg / static_cast<double>(a.theta_deg.size() - 1);
    const double phi_step = isotropic ? 180.0 / static_cast<double>(a.phi_deg.size() - 1)
                                      : 360.0 / static_cast<double>(a.phi_deg.size());
    if (theta_step < theta_step_deg - 1e-9 || phi_step < phi_step_deg - 1e-9 || a.nodes() > max_nodes) break;
    limits.max_level = level;
  }
  limits.max_estimated_nodes = max_nodes;
  return limits;
}

std::vector<std::pair<int, long>> second_order_field_tables(const SecondOrderFieldLimits& limits, bool isotropic) {
  std::vector<std::pair<int, long>> tables;
  for (int level = 0; level <= limits.max_level; ++level)
    tables.emplace_back(kBrdfFieldTable - level,
                        static_cast<long>(second_order_field_axes(level, limits.theta_max_deg, isotropic).nodes()));
  return tables;
}

namespace {

Vec3 direction(double theta_deg, double phi_deg) {
  const double t = deg_to_rad(theta_deg), p = deg_to_rad(phi_deg);
  const double st = theta_deg == 90.0 ? 1.0 : std::sin(t), ct = theta_deg == 90.0 ? 0.0 : std::cos(t);
  return {st * std::cos(p), st * std::sin(p), ct};
}

struct NodeAngles {
  std::size_t ti, pi, to, po;
};

NodeAngles node_angles(const SecondOrderFieldAxes& a, std::size_t c) {
  const std::size_t nt = a.theta_deg.size(), np = a.phi_deg.size();
  if (a.isotropic) return {c / (nt * np), 0, (c / np) % nt, c % np};
  return {c / (np * nt * np), (c / (nt * np)) % np, (c / np) % nt, c % np};
}

// The node pair of directions: isotropic nodes put w_i at azimuth 180 deg, so that phi is w_o's azimuth from the
// mirror direction (as compute_brdf_grid does).
std::pair<Vec3, Vec3> node_directions(const SecondOrderFieldAxes& a, std::size_t c) {
  const NodeAngles n = node_angles(a, c);
  if (a.isotropic)
    return {direction(a.theta_deg[n.ti], 180.0), direction(a.theta_deg[n.to], a.phi_deg[n.po])};
  return {direction(a.theta_deg[n.ti], a.phi_deg[n.pi]), direction(a.theta_deg[n.to], a.phi_deg[n.po])};
}

// The node that stands for c: the smallest index among its images under the symmetries (reciprocity, w_i <-> w_o;
// a normal direction's azimuth is irrelevant; central symmetry and the mirror plane for 4D nodes).
class NodeSymmetry {
 public:
  NodeSymmetry(const SecondOrderFieldAxes& a, const SlopeDistribution& slopes) : a_(a) {
    if (a.isotropic) return;
    const std::size_t np = a.phi_deg.size();
    if (const auto axis = slopes.mirror_axis()) {
      // phi -> 2 phi0 - phi maps the nodes onto themselves when 2 phi0 is a multiple of the step.
      const double steps = 2.0 * rad_to_deg(*axis) / (360.0 / static_cast<double>(np));
      if (std::abs(steps - std::round(steps)) < 1e-9) {
        mirror_ = true;
        const long m = static_cast<long>(std::llround(steps)) % static_cast<long>(np);
        mirror_shift_ = static_cast<std::size_t>(m < 0 ? m + static_cast<long>(np) : m);
      }
    }
  }
  std::size_t canonical(std::size_t c) const {
    NodeAngles n = node_angles(a_, c);
    if (a_.isotropic) {
      if (n.ti == 0 || n.to == 0) n.po = 0;
      // Reciprocity: (theta_o, theta_i) at the same azimuth from the mirror is the same pair, reversed.
      return std::min(a_.index(n.ti, 0, n.to, n.po), a_.index(n.to, 0, n.ti, n.po));
    }
    const std::size_t np = a_.phi_deg.size();
    const NodeAngles central{n.ti, (n.pi + np / 2) % np, n.to, (n.po + np / 2) % np};
    std::size_t best = std::min(settle_either_way(n), settle_either_way(central));
    if (mirror_) {
      best = std::min(best, settle_either_way(mirrored(n)));
      best = std::min(best, settle_either_way(mirrored(central)));
    }
    return best;
  }

 private:
  std::size_t settle(NodeAngles n) const {
    if (n.ti == 0) n.pi = 0;
    if (n.to == 0) n.po = 0;
    return a_.index(n.ti, n.pi, n.to, n.po);
  }
  // The node and its reciprocal (w_i and w_o exchanged), whichever has the smaller index.
  std::size_t settle_either_way(NodeAngles n) const {
    return std::min(settle(n), settle(NodeAngles{n.to, n.po, n.ti, n.pi}));
  }
  NodeAngles mirrored(NodeAngles n) const {
    const std::size_t np = a_.phi_deg.size();
    return {n.ti, (mirror_shift_ + np - n.pi) % np, n.to, (mirror_shift_ + np - n.po) % np};
  }
  const SecondOrderFieldAxes& a_;
  bool mirror_ = false;
  std::size_t mirror_shift_ = 0;
};

// Linear weights on uniform nodes: x in node units, clamped to [0, n - 1].
struct Bracket {
  std::size_t k0 = 0, k1 = 0;
  double w1 = 0;
};
Bracket bracket(double x, std::size_t n) {
  if (n < 2) return {};
  x = std::clamp(x, 0.0, static_cast<double>(n - 1));
  const std::size_t k = std::min(n - 2, static_cast<std::size_t>(x));
  return {k, k + 1, x - static_cast<double>(k)};
}
// Periodic: phi in degrees over n nodes of [0, 360).
Bracket bracket_periodic(double phi_deg, std::size_t n) {
  double x = std::fmod(phi_deg, 360.0);
  if (x < 0.0) x += 360.0;
  x *= static_cast<double>(n) / 360.0;
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(x));
  return {k, (k + 1) % n, x - static_cast<double>(k)};
}

struct Level {
  SecondOrderFieldAxes axes;
  std::vector<double> value, std_error, target;
  std::vector<long> paths;
  std::vector<unsigned char> at_budget;
  std::size_t estimated = 0;
};

// Every node of a level: the distinct ones estimated (in parallel, checkpointed), the others copied.
Level estimate_level(const EmbrechtsModel& model, const FirstOrderFn& first_order, const SecondOrderSettings& so,
                     int level, double theta_max_deg, int nthreads, const SecondOrderCheckpoint& checkpoint) {
  Level L;
  L.axes = second_order_field_axes(level, theta_max_deg, model.slopes().is_isotropic());
  const std::size_t n = L.axes.nodes();
  const NodeSymmetry symmetry(L.axes, model.slopes());
  std::vector<std::size_t> canonical(n);
  std::vector<long> ids;
  for (std::size_t c = 0; c < n; ++c) {
    canonical[c] = symmetry.canonical(c);
    if (canonical[c] == c) ids.push_back(static_cast<long>(c));
  }
  L.estimated = ids.size();
  L.target.assign(n, 0.0);
  std::vector<double> q1(n, 0.0);
  for (long id : ids) {
    const auto [w_i, w_o] = node_directions(L.axes, static_cast<std::size_t>(id));
    q1[static_cast<std::size_t>(id)] = first_order(w_i, w_o);
  }
  const SecondOrderCheckpoint ck{checkpoint.store, checkpoint.table - level, checkpoint.stop, checkpoint.ranks};
  const std::uint64_t base = (std::uint64_t{1} << 59) + (static_cast<std::uint64_t>(level) << 40);
  const std::vector<SecondOrderCell> cells =
      estimate_cell_list(ids, nthreads, ck, "second-order field of the grid interrupted", [&](long id) {
        const auto [w_i, w_o] = node_directions(L.axes, static_cast<std::size_t>(id));
        const AdaptiveEstimate e =
            second_order_q(model, w_i, w_o, CounterRng(so.seed, base + static_cast<std::uint64_t>(id)), so.absolute,
                           so.relative, q1[static_cast<std::size_t>(id)], so.field_min_paths, so.max_paths);
        return SecondOrderCell{e.value, e.std_error, e.paths, !e.converged};
      });
  L.value.assign(n, 0.0);
  L.std_error.assign(n, 0.0);
  L.paths.assign(n, 0);
  L.at_budget.assign(n, 0);
  std::vector<std::size_t> slot(n, 0);
  for (std::size_t k = 0; k < ids.size(); ++k) slot[static_cast<std::size_t>(ids[k])] = k;
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t k = slot[canonical[c]];
    L.value[c] = cells[k].value;
    L.std_error[c] = cells[k].std_error;
    L.target[c] = std::max(so.absolute, so.relative * q1[canonical[c]]);
    if (canonical[c] == c) {
      L.paths[c] = cells[k].paths;
      L.at_budget[c] = cells[k].at_budget ? 1 : 0;
    }
  }
  return L;
}

}  // namespace

// ---- interpolation --------------------------------------------------------------------------------------------

SecondOrderField::Slice::Value SecondOrderField::Slice::at(double theta_o_deg, double phi_o_deg) const {
  const SecondOrderFieldAxes& a = *axes_;
  const std::size_t nt = a.theta_deg.size(), np = a.phi_deg.size();
  const Bracket t = bracket(theta_o_deg / a.theta_deg.back() * static_cast<double>(nt - 1), nt);
  Bracket p;
  if (a.isotropic) {
    double d = std::fmod(phi_o_deg - mirror_phi_deg_, 360.0);
    if (d < 0.0) d += 360.0;
    if (d > 180.0) d = 360.0 - d;
    p = bracket(d / 180.0 * static_cast<double>(np - 1), np);
  } else {
    p = bracket_periodic(phi_o_deg, np);
  }
  const double w[4] = {(1 - t.w1) * (1 - p.w1), (1 - t.w1) * p.w1, t.w1 * (1 - p.w1), t.w1 * p.w1};
  const std::size_t k[4] = {t.k0 * np + p.k0, t.k0 * np + p.k1, t.k1 * np + p.k0, t.k1 * np + p.k1};
  Value out;
  double var = 0.0;
  for (int j = 0; j < 4; ++j) {
    out.value += w[j] * value_[k[j]];
    var += w[j] * w[j] * variance_[k[j]];
  }
  out.std_error = std::sqrt(var);
  return out;
}

SecondOrderField::Slice::Slice(const SecondOrderFieldAxes& a, const std::vector<double>& value,
                               const std::vector<double>& se, double theta_i_deg, double phi_i_deg)
    : axes_(&a), mirror_phi_deg_(phi_i_deg + 180.0) {
  const std::size_t nt = a.theta_deg.size(), np = a.phi_deg.size(), m = nt * np;
  value_.assign(m, 0.0);
  variance_.assign(m, 0.0);
  const Bracket t = bracket(theta_i_deg / a.theta_deg.back() * static_cast<double>(nt - 1), nt);
  auto add = [&](std::size_t first, double w) {
    if (w == 0.0) return;
    for (std::size_t k = 0; k < m; ++k) {
      value_[k] += w * value[first + k];
      variance_[k] += w * w * se[first + k] * se[first + k];
    }
  };
  if (a.isotropic) {
    add(a.index(t.k0, 0, 0, 0), 1 - t.w1);
    add(a.index(t.k1, 0, 0, 0), t.w1);
  } else {
    const Bracket p = bracket_periodic(phi_i_deg, np);
    add(a.index(t.k0, p.k0, 0, 0), (1 - t.w1) * (1 - p.w1));
    add(a.index(t.k0, p.k1, 0, 0), (1 - t.w1) * p.w1);
    add(a.index(t.k1, p.k0, 0, 0), t.w1 * (1 - p.w1));
    add(a.index(t.k1, p.k1, 0, 0), t.w1 * p.w1);
  }
}

// ---- refinement -----------------------------------------------------------------------------------------------

namespace {

// The coarse level against the finer one at the finer one's new nodes, in units of the target: the 99th percentile
// and the maximum of max(0, |difference| - 2 se) / target.
std::pair<double, double> interpolation_error(const Level& coarse, const Level& fine) {
  const SecondOrderFieldAxes& a = fine.axes;
  const std::size_t nt = a.theta_deg.size(), np = a.phi_deg.size();
  std::vector<double> errors;
  for (std::size_t ti = 0; ti < nt; ++ti)
    for (std::size_t pi = 0; pi < (a.isotropic ? 1 : np); ++pi) {
      const double phi_i = a.isotropic ? 180.0 : a.phi_deg[pi];
      const SecondOrderField::Slice slice(coarse.axes, coarse.value, coarse.std_error, a.theta_deg[ti], phi_i);
      const bool old_incidence = ti % 2 == 0 && (a.isotropic || pi % 2 == 0);
      for (std::size_t to = 0; to < nt; ++to)
        for (std::size_t po = 0; po < np; ++po) {
          if (old_incidence && to % 2 == 0 && po % 2 == 0) continue;  // a node of the coarse level
          const std::size_t c = a.index(ti, pi, to, po);
          const SecondOrderField::Slice::Value v = slice.at(a.theta_deg[to], a.phi_deg[po]);
          const double d = std::abs(v.value - fine.value[c]);
          const double sigma = std::sqrt(v.std_error * v.std_error + fine.std_error[c] * fine.std_error[c]);
          errors.push_back(std::max(0.0, d - 2.0 * sigma) / fine.target[c]);
        }
    }
  if (errors.empty()) return {0.0, 0.0};
  std::sort(errors.begin(), errors.end());
  const std::size_t k = std::min(errors.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(errors.size())));
  return {errors[k], errors.back()};
}

// The summary of the accepted level: its nodes at the budget and the worst se / target.
void summarise(const Level& L, SecondOrderFieldReport& r) {
  r.level = L.axes.level;
  r.nodes = L.axes.nodes();
  r.nodes_at_budget = 0;
  r.worst_std_error_to_target = 0;
  for (std::size_t c = 0; c < L.value.size(); ++c) {
    r.nodes_at_budget += L.at_budget[c];
    if (L.paths[c] > 0 && L.target[c] > 0.0)
      r.worst_std_error_to_target = std::max(r.worst_std_error_to_target, L.std_error[c] / L.target[c]);
  }
}

}  // namespace

SecondOrderField estimate_second_order_field(const EmbrechtsModel& model, const FirstOrderFn& first_order,
                                             const SecondOrderSettings& settings, const SecondOrderFieldLimits& limits,
                                             int threads, const SecondOrderCheckpoint& checkpoint) {
  const auto t0 = std::chrono::steady_clock::now();
  const int nthreads = resolve_threads(threads);
  SecondOrderField field;
  SecondOrderFieldReport& rep = field.report_;
  Level coarse = estimate_level(model, first_order, settings, 0, limits.theta_max_deg, nthreads, checkpoint);
  rep.estimated_nodes = coarse.estimated;
  for (std::size_t c = 0; c < coarse.paths.size(); ++c) rep.total_paths += coarse.paths[c];
  for (int level = 1;; ++level) {
    Level fine = estimate_level(model, first_order, settings, level, limits.theta_max_deg, nthreads, checkpoint);
    rep.estimated_nodes += fine.estimated;
    for (std::size_t c = 0; c < fine.paths.size(); ++c) rep.total_paths += fine.paths[c];
    const auto [p99, worst] = interpolation_error(coarse, fine);
    rep.interpolation_error_p99 = p99;
    rep.interpolation_error_max = worst;
    rep.converged = p99 <= 1.0;
    // The next level's distinct nodes: about 2^dims times this one's.
    const std::size_t growth = model.slopes().is_isotropic() ? 8 : 16;
    const bool affordable = fine.estimated * growth <= limits.max_estimated_nodes;
    coarse = std::move(fine);
    if ((rep.converged && level >= limits.min_level) || level >= limits.max_level || !affordable) break;
  }
  summarise(coarse, rep);
  field.axes_ = coarse.axes;
  field.value_ = std::move(coarse.value);
  field.std_error_ = std::move(coarse.std_error);
  rep.seconds = seconds_since(t0);
  return field;
}

std::size_t second_order_field_distinct_nodes(int level, double theta_max_deg, const SlopeDistribution& slopes) {
  const SecondOrderFieldAxes a = second_order_field_axes(level, theta_max_deg, slopes.is_isotropic());
  const NodeSymmetry symmetry(a, slopes);
  std::size_t distinct = 0;
  for (std::size_t c = 0; c < a.nodes(); ++c) distinct += symmetry.canonical(c) == c;
  return distinct;
}

SecondOrderFieldPilot pilot_second_order_field(const EmbrechtsModel& model, const FirstOrderFn& first_order,
                                               std::uint64_t seed, double theta_max_deg, long paths, int threads,
                                               const RankGroup* ranks) {
  const auto t0 = std::chrono::steady_clock::now();
  SecondOrderFieldPilot out;
  const double amplitude = model.rough_amplitude();
  const SecondOrderFieldAxes a = second_order_field_axes(0, theta_max_deg, model.slopes().is_isotropic());
  const NodeSymmetry symmetry(a, model.slopes());
  std::vector<std::size_t> ids;
  for (std::size_t c = 0; c < a.nodes(); ++c)
    if (symmetry.canonical(c) == c) ids.push_back(c);
  out.nodes = ids.size();
  if (amplitude == 0.0 || ids.empty()) return out;
  const WalkSurface surface = walk_surface_of(model);
  const std::uint64_t base = (std::uint64_t{1} << 58) + (std::uint64_t{1} << 50);  // not a field stream
  const int nthreads = resolve_threads(threads);
  std::vector<double> node(3 * ids.size(), 0.0);  // (size, resolution, unit) per node
  shared_map(ranks, static_cast<long>(ids.size()), 3, nthreads, node.data(), [&](long k, double* out) {
    const auto [w_i, w_o] = node_directions(a, ids[static_cast<std::size_t>(k)]);
    const double q1 = first_order(w_i, w_o);
    const OrderEstimate e = estimate_orders(surface, w_i, w_o, 2, CounterRng(seed, base + static_cast<std::uint64_t>(k)),
                                            paths, WalkOptions{false});
    const double q2 = amplitude * e.mean[1], se = amplitude * e.std_error[1];
    out[0] = out[1] = out[2] = 0.0;
    if (q1 > 0.0) {
      out[0] = (std::abs(q2) + se) / q1;
      out[1] = se / q1;
      out[2] = static_cast<double>(paths) * (se / q1) * (se / q1);
    }
  });
  double sum = 0.0;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    out.size = std::max(out.size, node[3 * k]);
    out.resolution = std::max(out.resolution, node[3 * k + 1]);
    sum += node[3 * k + 2];
  }
  out.paths_for_unit_relative = sum / static_cast<double>(ids.size());
  out.total_paths = paths * static_cast<long>(ids.size());
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace rb
