// heightfield-trace: ray-traced statistics over generated Gaussian random surfaces, the independent check of
// the model's shadowing (eq. (3), (4)) and of multiple-reflection energy (see docs/heightfield-validation.md).
//
//   heightfield-trace field   --s 0.5 1 2                      slope and height statistics of the fields
//   heightfield-trace masking --s 1 --theta 30 60 75           C(theta): traced, projected-area, eq. (3)
//   heightfield-trace joint   --s 1 --theta 60 --phi 0 90 180  C1, C2, G and K(phi) vs eq. (4)
//   heightfield-trace orders  --s 1 --theta 0 60 --ior none 1.5  energy after 1, 2, 3+ reflections
//   heightfield-trace orders  --s 0.7 --s-y 1.5 --phi 0 90 ...  the same on anisotropic fields, at fixed azimuths
// Angles in degrees on the command line; lengths in grid spacings. --csv FILE writes the table as CSV too.
// --fields M averages M independent fields (error = standard error of the mean over fields). In `orders`
// the column n = 0 stands for rho = 1 (mirror facets).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <stdexcept>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/core.h>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heightfield/measurements.h"
#include "heightfield/model_reference.h"
#include "heightfield/surface_synthesis.h"
#include "model/geometry.h"
#include "parallel/stopwatch.h"
#include "parallel/threads.h"

using namespace rb;
using namespace rb::hf;

namespace {

struct Common {
  int n = 1024;
  double corr_length = 8.0;
  std::vector<double> s{1.0};
  double s_y = 0.0;  // roughness along y of anisotropic fields (s then along x); 0: isotropic
  std::uint64_t seed = 1;
  int fields = 1;
  std::uint64_t rays = 200000;
  int threads = 0;
  std::string csv;
};

// One table cell. Measured cells carry a standard error; over several fields they are averaged and their
// error becomes the standard error of the mean over the fields (which then includes the field-to-field
// scatter, not only the Monte Carlo noise of the rays on one field).
struct Cell {
  // key: a parameter of the row; model: the model's prediction; measured: a Monte Carlo estimate with its
  // standard error; sample: a statistic of one field without Monte Carlo noise (printed alone; over several
  // fields it becomes measured, mean and standard error over the fields); count: summed over fields.
  enum class Kind { key, model, measured, sample, count };
  std::string name;
  Kind kind;
  Estimate e;
  int digits = 4;
};
using Row = std::vector<Cell>;

Cell key(std::string name, double v) { return {std::move(name), Cell::Kind::key, {v, 0}, 1}; }
Cell model(std::string name, double v, int digits = 4) { return {std::move(name), Cell::Kind::model, {v, 0}, digits}; }
Cell measured(std::string name, Estimate e, int digits = 4) {
  return {std::move(name), Cell::Kind::measured, e, digits};
}
Cell sample(std::string name, double v, int digits = 4) { return {std::move(name), Cell::Kind::sample, {v, 0}, digits}; }
Cell count(std::string name, double v) { return {std::move(name), Cell::Kind::count, {v, 0}, 0}; }

Row combine(const std::vector<Row>& per_field) {
  Row out = per_field.front();
  const std::size_t m = per_field.size();
  if (m == 1) return out;
  for (std::size_t c = 0; c < out.size(); ++c) {
    if (out[c].kind == Cell::Kind::count) {
      double sum = 0;
      for (const Row& r : per_field) sum += r[c].e.value;
      out[c].e.value = sum;
    } else if (out[c].kind == Cell::Kind::measured || out[c].kind == Cell::Kind::sample) {
      out[c].kind = Cell::Kind::measured;
      std::vector<double> v;
      for (const Row& r : per_field)
        if (std::isfinite(r[c].e.value)) v.push_back(r[c].e.value);
      if (v.size() < 2) {
        out[c].e = v.empty() ? Estimate{NAN, NAN} : Estimate{v[0], NAN};
        continue;
      }
      double mean = 0, ss = 0;
      for (double x : v) mean += x;
      mean /= v.size();
      for (double x : v) ss += (x - mean) * (x - mean);
      out[c].e = {mean, std::sqrt(ss / (v.size() - 1) / v.size())};
    }
  }
  return out;
}

class Table {
 public:
  explicit Table(const std::string& csv_path) {
    if (!csv_path.empty()) {
      csv_ = std::fopen(csv_path.c_str(), "w");
      if (!csv_) throw std::runtime_error("cannot write " + csv_path);
    }
  }
  ~Table() {
    if (csv_) std::fclose(csv_);
  }
  void add(const Row& row) {
    if (!header_done_) {
      std::string h, c;
      for (const Cell& cell : row) {
        h += fmt::format(" {:>{}}", cell.kind == Cell::Kind::measured ? cell.name + " ± se" : cell.name, width(cell));
        c += (c.empty() ? "" : ",") + cell.name + (cell.kind == Cell::Kind::measured ? "," + cell.name + "_se" : "");
      }
      fmt::print("{}\n", h);
      if (csv_) std::fputs((c + "\n").c_str(), csv_);
      header_done_ = true;
    }
    std::string line, c;
    for (const Cell& cell : row) {
      std::string text;
      switch (cell.kind) {
        case Cell::Kind::key: text = fmt::format("{:g}", cell.e.value); break;
        case Cell::Kind::model:
        case Cell::Kind::sample: text = fmt::format("{:.{}f}", cell.e.value, cell.digits); break;
        case Cell::Kind::count: text = fmt::format("{:.0f}", cell.e.value); break;
        case Cell::Kind::measured:
          text = fmt::format("{:.{}f} ± {:.{}f}", cell.e.value, cell.digits, cell.e.std_error, cell.digits);
          break;
      }
      line += fmt::format(" {:>{}}", text, width(cell));
      c += (c.empty() ? "" : ",") + fmt::format("{}", cell.e.value) +
           (cell.kind == Cell::Kind::measured ? fmt::format(",{}", cell.e.std_error) : "");
    }
    fmt::print("{}\n", line);
    std::fflush(stdout);
    if (csv_) {
      std::fputs((c + "\n").c_str(), csv_);
      std::fflush(csv_);
    }
  }

 private:
  static int width(const Cell& c) {
    switch (c.kind) {
      case Cell::Kind::key: return 6;
      case Cell::Kind::model:
      case Cell::Kind::sample: return std::max<int>(8, static_cast<int>(c.name.size()));
      case Cell::Kind::count: return std::max<int>(9, static_cast<int>(c.name.size()));
      default: return 19;  // "0.12345 ± 0.12345"
    }
  }
  std::FILE* csv_ = nullptr;
  bool header_done_ = false;
};

// For each s: builds fields seed, seed+1, ... and runs `rows(field, s, field_index)` on each, then averages.
template <class RowsOfField>
void run_over_fields(const Common& c, Table& table, RowsOfField&& rows_of_field) {
  for (double s : c.s) {
    std::vector<std::vector<Row>> per_field;
    for (int m = 0; m < c.fields; ++m) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::uint64_t seed = c.seed + static_cast<std::uint64_t>(m);
      const HeightField f = synthesize_gaussian_surface({c.n, c.corr_length, s, seed, c.s_y});
      fmt::print("# field n={} l={} s={}{} seed={}: h in [{:.3f}, {:.3f}]\n", c.n, c.corr_length, s,
                 c.s_y > 0.0 ? fmt::format(" s_y={}", c.s_y) : std::string(), seed, f.min_height(), f.max_height());
      per_field.push_back(rows_of_field(f, s, seed));
      fmt::print("#   {:.1f} s\n", seconds_since(t0));
    }
    for (std::size_t r = 0; r < per_field.front().size(); ++r) {
      std::vector<Row> same_row;
      for (const auto& rows : per_field) same_row.push_back(rows[r]);
      table.add(combine(same_row));
    }
  }
}

void run_field(const Common& c) {
  Table table(c.csv);
  run_over_fields(c, table, [&](const HeightField& f, double s, std::uint64_t) {
    const FieldStatistics st = measure_field_statistics(f);
    const int lag = static_cast<int>(std::lround(c.corr_length));
    const double acf = height_autocorrelation_x(f, lag);
    const double l = c.corr_length;
    Row row{key("s", s), sample("var_gx", st.slope_x_variance, 5),
            sample("var_gy", st.slope_y_variance, 5), model("1/(2s^2)", 0.5 / (s * s), 5),
            sample("sigma_h", std::sqrt(st.height_variance)), model("l/(2s)", l / (2 * s)),
            key("lag", lag), sample("acf", acf), model("exp(-lag^2/l^2)", std::exp(-lag * lag / (l * l)))};
    if (c.s_y > 0.0) row.push_back(model("1/(2s_y^2)", 0.5 / (c.s_y * c.s_y), 5));
    return std::vector<Row>{row};
  });
}

void run_masking(const Common& c, const std::vector<double>& thetas) {
  Table table(c.csv);
  run_over_fields(c, table, [&](const HeightField& f, double s, std::uint64_t seed) {
    const HeightFieldTracer tracer(f);
    std::vector<Row> rows;
    for (double deg : thetas) {
      const MaskingResult r = measure_masking(tracer, deg_to_rad(deg), s, c.rays, seed + 1000, c.threads);
      rows.push_back({key("s", s), key("theta", deg), measured("C_traced", r.traced),
                      sample("C_area", r.projected_area_ratio), model("C_eq3", r.model),
                      count("lost", static_cast<double>(r.lost))});
    }
    return rows;
  });
}

// The K that Smith's height-correlated G2 = 1 / (1 + Lambda1 + Lambda2) implies in eq. (4)'s form, with the
// model's C1, C2: (G2 - min) / (C1 C2 - min). Independent of phi (Smith ignores the azimuth), except that the
// measurement is exactly K = 0 at phi = 180 deg, theta1 = theta2 (the same direction twice).
double k_smith_hc(const JointMaskingResult& r) {
  const double lo = std::min(r.model_c1, r.model_c2), den = r.model_c1 * r.model_c2 - lo;
  return den != 0.0 ? (r.model_joint_height_correlated - lo) / den : NAN;
}

void run_joint(const Common& c, const std::vector<double>& thetas, const std::vector<double>& phis, double cone_deg) {
  Table table(c.csv);
  run_over_fields(c, table, [&](const HeightField& f, double s, std::uint64_t seed) {
    const HeightFieldTracer tracer(f);
    std::vector<Row> rows;
    for (double th : thetas)
      for (double ph : phis) {
        const JointMaskingResult r = measure_joint_masking(tracer, deg_to_rad(th), deg_to_rad(th), deg_to_rad(ph), s,
                                                           deg_to_rad(cone_deg), c.rays, seed + 2000, 8, c.threads);
        rows.push_back({key("s", s), key("theta", th), key("phi", ph), measured("C1", r.c1), measured("G", r.joint),
                        measured("K", r.k, 3), model("K_eq4", r.model_k), model("K_smith_hc", k_smith_hc(r)),
                        model("G_eq4", r.model_joint_eq4),
                        model("G_smith_hc", r.model_joint_height_correlated), model("C_eq3", r.model_c1),
                        count("triangles", static_cast<double>(r.candidates))});
      }
    return rows;
  });
}

// Isotropic fields: random azimuths, with the isotropic model's first orders beside. Anisotropic fields (--s-y):
// the azimuths of --phi (w_i = (sin cos phi, sin sin phi, cos)), and columns s_y and phi; the model columns are
// left out (the walk of `roadbrdf orders --slopes` gives the anisotropic model's orders).
void run_orders(const Common& c, const std::vector<double>& thetas, const std::vector<std::string>& iors,
                const std::vector<double>& phis) {
  Table table(c.csv);
  const bool anisotropic = c.s_y > 0.0;
  run_over_fields(c, table, [&](const HeightField& f, double s, std::uint64_t seed) {
    const HeightFieldTracer tracer(f);
    std::vector<Row> rows;
    for (const std::string& ior : iors) {
      const std::optional<double> n = (ior == "none" || ior == "mirror") ? std::nullopt
                                                                        : std::optional<double>(std::stod(ior));
      for (double th : thetas)
        for (double ph : anisotropic ? phis : std::vector<double>{0.0}) {
          const std::optional<double> phi1 = anisotropic ? std::optional<double>(deg_to_rad(ph)) : std::nullopt;
          const OrderResult r =
              measure_scattering_orders(tracer, deg_to_rad(th), n, c.rays, seed + 3000, 2, 1000, c.threads, phi1);
          const int dg = n ? 5 : 4;  // Fresnel energies are ~1e-2: one more digit
          Row row{key("s", s)};
          if (anisotropic) row.push_back(key("s_y", c.s_y));
          row.push_back(key("n", n ? *n : 0.0));
          row.push_back(key("theta", th));
          if (anisotropic) row.push_back(key("phi", ph));
          for (Cell cell : {measured("E1", r.by_order[0], dg), measured("E2", r.by_order[1], dg),
                            measured("E3+", r.higher, dg), measured("total", r.total, dg)})
            row.push_back(cell);
          if (!anisotropic) {
            row.push_back(model("E1_eq4", first_order_albedo(deg_to_rad(th), s, n, ShadowingCombination::embrechts_eq4), dg));
            row.push_back(
                model("E1_hc", first_order_albedo(deg_to_rad(th), s, n, ShadowingCombination::smith_height_correlated), dg));
            row.push_back(
                model("E1_unc", first_order_albedo(deg_to_rad(th), s, n, ShadowingCombination::smith_uncorrelated), dg));
          }
          row.push_back(count("lost", static_cast<double>(r.lost)));
          rows.push_back(std::move(row));
        }
    }
    return rows;
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"heightfield-trace: ray-traced shadowing and multiple-reflection statistics of Gaussian surfaces"};
  app.require_subcommand(1);
  Common c;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("--n", c.n, "grid size (power of two)")->capture_default_str();
    sub->add_option("--corr-length", c.corr_length, "correlation length l in grid spacings")->capture_default_str();
    sub->add_option("--s", c.s, "roughness s (rms slope 1/s); several values allowed")->capture_default_str();
    sub->add_option("--seed", c.seed, "seed of the (first) field and of the rays")->capture_default_str();
    sub->add_option("--fields", c.fields,
                    "independent fields per s (seeds seed, seed+1, ...); > 1 averages them and reports the "
                    "standard error of the mean over the fields")
        ->capture_default_str();
    sub->add_option("--rays", c.rays, "rays per measurement")->capture_default_str();
    sub->add_option("--threads", c.threads, "OpenMP threads (0: default); results do not depend on it");
    sub->add_option("--csv", c.csv, "also write the table as CSV to this file");
  };
  std::vector<double> thetas{30, 60, 75};
  std::vector<double> phis{0, 45, 90, 135, 180};
  std::vector<std::string> iors{"none", "1.5"};
  double cone_deg = 5.0;

  auto* field = app.add_subcommand("field", "slope and height statistics of the generated fields");
  add_common(field);
  auto* masking = app.add_subcommand("masking", "C(theta): traced, projected-area ratio, eq. (3)");
  add_common(masking);
  masking->add_option("--theta", thetas, "polar angles in degrees")->capture_default_str();
  auto* joint = app.add_subcommand("joint", "joint shadowing-masking and K(phi) vs eq. (4), theta1 = theta2");
  add_common(joint);
  joint->add_option("--theta", thetas, "theta1 = theta2 in degrees")->capture_default_str();
  joint->add_option("--phi", phis, "model azimuths in degrees (0 forward, 180 backscattering)")->capture_default_str();
  joint->add_option("--cone", cone_deg, "half-angle (deg) of the cone of facet normals around h (180: all facets)")->capture_default_str();
  auto* orders = app.add_subcommand("orders", "energy escaping after 1, 2, 3+ reflections");
  add_common(orders);
  orders->add_option("--theta", thetas, "incidence angles in degrees")->capture_default_str();
  orders->add_option("--ior", iors, "facet index: 'none' for rho = 1, or a real n (Fresnel)")->capture_default_str();
  std::vector<double> order_phis{0.0, 90.0};
  orders->add_option("--phi", order_phis, "incidence azimuths in degrees (anisotropic fields only)")->capture_default_str();
  for (CLI::App* sub : {field, orders})
    sub->add_option("--s-y", c.s_y, "roughness along y (rms slope 1/s_y): anisotropic fields, s along x")
        ->check(CLI::PositiveNumber);

  CLI11_PARSE(app, argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (*field) run_field(c);
    if (*masking) run_masking(c, thetas);
    if (*joint) run_joint(c, thetas, phis, cone_deg);
    if (*orders) run_orders(c, thetas, iors, order_phis);
  } catch (const std::exception& e) {
    fmt::print(stderr, "heightfield-trace: {}\n", e.what());
    return 1;
  }
  fmt::print("# {} rays per row, {} thread(s), {:.1f} s\n", c.rays, rb::resolve_threads(c.threads),
             seconds_since(t0));
  return 0;
}
