#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "io_out/chunk_codec.h"
#include "io_out/chunk_pipeline.h"
#include "io_out/dataset_writing.h"
#include "io_out/groups.h"
#include "parallel/threads.h"
#include "storage/background_sync.h"

namespace rb {

void write_brdf_group(const h5::Group& root, const BrdfGrid& grid, int threads) {
  const h5::Group g = root.create_group("brdf");
  const size_t ni = grid.axes.theta_i_deg.size(), no = grid.axes.theta_o_deg.size(), np = grid.axes.phi_deg.size();
  const h5::Dataset d_ti = write_scale_1d(g, "theta_i_deg", grid.axes.theta_i_deg, "deg");
  const h5::Dataset d_to = write_scale_1d(g, "theta_o_deg", grid.axes.theta_o_deg, "deg");
  const h5::Dataset d_phi = write_scale_1d(g, "phi_deg", grid.axes.phi_deg, "deg");
  // Chunks of whole phi rows for a block of theta_o: users slice by (theta_i, theta_o) pairs.
  h5::DatasetOptions opt;
  opt.chunk = {1, std::min<hsize_t>(no, 64), np};
  opt.deflate_level = 1;
  opt.shuffle = true;
  const h5::Group terms = g.create_group("terms");
  auto make3 = [&](const h5::Group& grp, const char* name) {
    h5::Dataset d = h5::create_dataset(grp, name, {ni, no, np}, "float64", opt);
    d.set_units("sr^-1");
    h5::attach_scale(d, 0, d_ti);
    h5::attach_scale(d, 1, d_to);
    h5::attach_scale(d, 2, d_phi);
    return d;
  };
  const h5::Dataset d_q = make3(g, "q"), d_rough = make3(terms, "rough"), d_volume = make3(terms, "volume");
  // Every chunk is encoded in parallel (io_out/chunk_codec.h, level 1: the same fast coder as the 4D grid) from the
  // grid itself (q and the volume term expanded from their factors only here) and stored in order by whichever
  // encoding thread holds the chunk due next (io_out/chunk_pipeline.h): HDF5's own deflate filter is
  // single-threaded and took 2.9 s for the 3 x 47 MB of a 1-deg grid, a hundred times the computing.
  const size_t rows = opt.chunk[1], chunks_per_plane = (no + rows - 1) / rows, chunk_cells = rows * np;
  const size_t per_plane = 3 * chunks_per_plane, count = ni * per_plane;
  const h5::Dataset* datasets[3] = {&d_rough, &d_volume, &d_q};
  BackgroundSync sync(h5::posix_descriptor(g));
  const int nthreads = resolve_threads(threads);
  ChunkPipeline pipeline(count, 4 * static_cast<size_t>(nthreads), [&](size_t c, const EncodedChunk& ch) {
    const size_t i = c / per_plane, k = (c % per_plane) / chunks_per_plane, b = c % chunks_per_plane;
    datasets[k]->write_chunk({i, b * rows, 0}, ch.filter_mask, ch.data(), ch.size());
    sync.wrote(ch.size());
  });
  bool finite = true;
#pragma omp parallel num_threads(nthreads) reduction(&& : finite)
  {
    ChunkEncoder encoder;
    std::vector<double> values(chunk_cells);
#pragma omp for schedule(dynamic, 1)
    for (long c = 0; c < static_cast<long>(count); ++c) {
      EncodedChunk* out = pipeline.slot(static_cast<size_t>(c));
      if (!out) continue;  // the writer failed: finish() reports it
      const size_t i = static_cast<size_t>(c) / per_plane, k = (static_cast<size_t>(c) % per_plane) / chunks_per_plane;
      const size_t first = (static_cast<size_t>(c) % chunks_per_plane) * rows, n_rows = std::min(rows, no - first);
      // The chunk's values; one that reaches past theta_o's end is padded with HDF5's fill value 0.
      std::fill(values.begin() + n_rows * np, values.end(), 0.0);
      for (size_t o = first; o < first + n_rows; ++o) {
        const double* rough = grid.rough.data() + grid.index(i, o, 0);
        double* dst = values.data() + (o - first) * np;
        for (size_t p = 0; p < np; ++p) {
          const double v = k == 0 ? 0.0 : grid.volume(i, o, p);
          dst[p] = k == 0 ? rough[p]
                 : k == 1 ? v
                          : rough[p] + v + (grid.second_order.empty() ? 0.0 : grid.second_order[grid.index(i, o, p)]);
        }
      }
      finite = encoder.encode(values.data(), chunk_cells, StoredType::float64, 1, *out) && finite;
      pipeline.publish(static_cast<size_t>(c));
    }
  }
  pipeline.finish();
  sync.finish("the grid " + g.path() + " to disk");
  if (!finite) throw std::runtime_error("internal error: non-finite value in /brdf");
  if (!grid.second_order.empty()) {  // optional pair (layout: present_with)
    require_finite(grid.second_order, "/brdf/terms/second_order");
    const h5::Dataset d_so = make3(terms, "second_order"), d_se = make3(terms, "second_order_stderr");
    const std::vector<hsize_t> zero{0, 0, 0}, all{ni, no, np};
    d_so.write_slab(zero, all, grid.second_order.data());
    d_se.write_slab(zero, all, grid.second_order_stderr.data());
    d_so.set_attribute("worst_relative_stderr", grid.second_order_worst_relative_std_error);
    d_so.set_attribute("cells_at_budget", static_cast<std::int64_t>(grid.second_order_cells_at_budget));
    if (grid.second_order_field) write_second_order_field_group(g, *grid.second_order_field, false);
  }
  h5::Dataset d_spec = write_1d(g, "specular_albedo", grid.specular_albedo, "1");
  h5::attach_scale(d_spec, 0, d_ti);
}

void write_spectral_brdf_group(const h5::Group& root, const SpectralBrdfScales& s, const std::string& grid) {
  const size_t nl = s.wavelength_nm.size();
  const h5::Group g = root.open_group(grid).create_group("spectral");
  const h5::Dataset d_l = write_scale_1d(g, "wavelength_nm", s.wavelength_nm, "nm");
  const std::vector<std::pair<const char*, const std::vector<double>*>> columns{
      {"alpha_v", &s.alpha_v}, {"volume_scale", &s.volume_scale}, {"weight", &s.weight}};
  for (const auto& [name, data] : columns) {
    h5::Dataset d = h5::write_dataset(g, name, {nl}, data->data());
    d.set_units("1");
    h5::attach_scale(d, 0, d_l);
  }
  g.set_attribute("alpha_v_effective", s.alpha_v_effective);
  g.set_attribute("reconstruction",
                  "q(lambda) = /" + grid + "/q + (volume_scale(lambda) - 1) * /" + grid + "/terms/volume");
}

}  // namespace rb
