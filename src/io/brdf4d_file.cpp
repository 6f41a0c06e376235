#include "io/brdf4d_file.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <future>
#include <stdexcept>
#include <string>
#include <vector>

#include <omp.h>
#include <zlib.h>

#include "io/chunk_codec.h"

namespace rb {

namespace {

// One compressed chunk as HDF5's pipeline would store it: filter_mask bit 1 is set when deflate did not shrink the
// shuffled bytes (the deflate filter is optional, so HDF5 itself would then store them undeflated).
struct Chunk {
  std::vector<unsigned char> bytes;
  std::uint32_t filter_mask = 0;
};

// One zlib stream per thread, reset for every chunk: a fresh deflateInit2 per chunk allocates and frees ~400 kB,
// which glibc serves with mmap/munmap, so that system time (page faults) exceeded the compression itself.
struct Deflater {
  z_stream z{};
  bool ready = false;
  int level = -1;
  z_stream* start(int lvl) {
    if (ready && lvl == level) return deflateReset(&z) == Z_OK ? &z : nullptr;
    if (ready) deflateEnd(&z);
    z = z_stream{};
    ready = deflateInit2(&z, lvl, Z_DEFLATED, 15, 8, Z_DEFAULT_STRATEGY) == Z_OK;
    level = lvl;
    return ready ? &z : nullptr;
  }
  Deflater() = default;
  Deflater(const Deflater&) = delete;
  Deflater& operator=(const Deflater&) = delete;
  ~Deflater() {
    if (ready) deflateEnd(&z);
  }
};

// float32 conversion, shuffle and deflate of one chunk; false if a value is not finite (or beyond float's range).
bool encode(const double* data, std::size_t n, int level, Deflater& deflater, std::vector<float>& narrow,
            std::vector<unsigned char>& scratch, Chunk& out) {
  const std::size_t raw = n * sizeof(float);
  if (level <= 0) {  // chunked, unfiltered storage: the floats as they are (no shuffle)
    narrow.resize(n);
    bool finite = true;
    for (std::size_t e = 0; e < n; ++e) {
      narrow[e] = static_cast<float>(data[e]);
      finite &= std::isfinite(narrow[e]);
    }
    out.bytes.resize(raw);
    std::memcpy(out.bytes.data(), narrow.data(), raw);
    out.filter_mask = 0;
    return finite;
  }
  scratch.resize(raw);
  const bool finite = narrow_and_shuffle4(data, n, scratch.data());
  bool ok = true;
  if (level == 1) {
    // Level 1 ("fast"): of the four byte planes of the shuffled floats only the last (sign, exponent and the top
    // mantissa bit) compresses well; the three mantissa planes are close to random (0.92-0.98 with zlib) and
    // are stored, unless more than a quarter of their bytes are zero (a term that vanishes, e.g. the volume
    // term with alpha_v = 0). io/chunk_codec.h writes that zlib stream directly.
    const bool rle[4] = {plane_is_compressible(scratch.data(), n), plane_is_compressible(scratch.data() + n, n),
                         plane_is_compressible(scratch.data() + 2 * n, n), true};
    zlib_planes(scratch.data(), n, 4, rle, out.bytes);
  } else {
    // Levels 2-9: zlib's default strategy on everything at that level.
    z_stream* zp = deflater.start(level);
    ok = zp != nullptr;
    out.bytes.resize(raw + raw / 8 + 1024);  // >= deflateBound
    if (ok) {
      zp->next_out = out.bytes.data();
      zp->avail_out = static_cast<uInt>(out.bytes.size());
      zp->next_in = scratch.data();
      zp->avail_in = static_cast<uInt>(raw);
      ok = deflate(zp, Z_FINISH) == Z_STREAM_END;
      if (ok) out.bytes.resize(zp->total_out);
    }
  }
  if (!ok || out.bytes.size() >= raw) {
    out.bytes.assign(scratch.begin(), scratch.end());
    out.filter_mask = 0x2;  // filter #1 (deflate) skipped
  } else {
    out.filter_mask = 0;
  }
  return finite;
}

h5::Dataset axis(const h5::Group& g, const char* name, const std::vector<double>& v) {
  h5::Dataset d = h5::write_dataset(g, name, {v.size()}, v.data());
  d.set_units("deg");
  h5::make_scale(d, name);
  return d;
}

}  // namespace

struct Brdf4DWriter::Impl {
  Axes4D axes;
  Brdf4DStorage storage;
  h5::Group group;
  h5::Dataset theta_i, phi_i, theta_o, phi_o;
  h5::Dataset data[3];  // q, rough, volume
  std::vector<Chunk> chunks[2];  // 3 per lobe of a block; one set is encoded while the other is stored
  std::vector<hsize_t> lobes[2];  // phi_i index of each lobe of the set
  int next_set = 0;
  std::size_t raw = 0, stored = 0;
  int fd = -1;  // the file's descriptor for h5::start_writeback, taken on the caller's thread
  std::future<void> storing;  // the plane being stored (last member: destroyed, i.e. waited for, first)

  void store(int set, hsize_t theta_i_index) {
    const std::size_t np = axes.phi_deg.size(), lobe = axes.theta_deg.size() * np, nl = lobes[set].size();
    for (std::size_t c = 0; c < 3 * nl; ++c) {
      const std::size_t k = c / nl, j = c % nl;
      const hsize_t offset[4] = {theta_i_index, lobes[set][j], 0, 0};
      const Chunk& ch = chunks[set][c];
      h5::check(H5Dwrite_chunk(data[k].id(), H5P_DEFAULT, ch.filter_mask, offset, ch.bytes.size(), ch.bytes.data()),
                "write chunk of " + data[k].path());
      stored += ch.bytes.size();
      raw += lobe * sizeof(float);
    }
    h5::start_writeback(fd);
  }
  void wait() {
    if (storing.valid()) storing.get();  // rethrows a failure of the writer's thread
  }
};

Brdf4DWriter::Brdf4DWriter(const h5::Group& root, const Axes4D& axes, const Brdf4DStorage& storage)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.axes = axes;
  s.storage = storage;
  s.group = root.create_group("brdf4d");
  s.group.set_attribute("phi_convention",
                        "phi_i, phi_o: azimuths of w_i and w_o in the surface frame (0 = x axis, counter-clockwise "
                        "seen from above); the model azimuth of the 3D grid is 180 - (phi_o - phi_i)");
  s.theta_i = axis(s.group, "theta_i_deg", axes.theta_deg);
  s.phi_i = axis(s.group, "phi_i_deg", axes.phi_deg);
  s.theta_o = axis(s.group, "theta_o_deg", axes.theta_deg);
  s.phi_o = axis(s.group, "phi_o_deg", axes.phi_deg);
  const hsize_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  h5::DatasetOptions opt;
  opt.chunk = {1, 1, nt, np};
  opt.deflate_level = static_cast<unsigned>(std::max(storage.deflate_level, 0));
  opt.shuffle = storage.deflate_level > 0;
  const h5::Group terms = s.group.create_group("terms");
  const char* names[3] = {"q", "rough", "volume"};
  for (int k = 0; k < 3; ++k) {
    s.data[k] = h5::create_dataset(k == 0 ? s.group : terms, names[k], {nt, np, nt, np}, "float32", opt);
    s.data[k].set_units("sr^-1");
    h5::attach_scale(s.data[k], 0, s.theta_i);
    h5::attach_scale(s.data[k], 1, s.phi_i);
    h5::attach_scale(s.data[k], 2, s.theta_o);
    h5::attach_scale(s.data[k], 3, s.phi_o);
  }
  s.data[0].set_attribute("description", "luminance coefficient (BRDF) without the specular delta term, rough + volume");
  s.fd = h5::posix_descriptor(s.group);
}

Brdf4DWriter::Brdf4DWriter(Reopen, const h5::Group& root, const Axes4D& axes, const Brdf4DStorage& storage)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.axes = axes;
  s.storage = storage;
  s.group = root.open_group("brdf4d");
  s.theta_i = s.group.open_dataset("theta_i_deg");
  s.phi_i = s.group.open_dataset("phi_i_deg");
  s.theta_o = s.group.open_dataset("theta_o_deg");
  s.phi_o = s.group.open_dataset("phi_o_deg");
  const hsize_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  const char* names[3] = {"q", "terms/rough", "terms/volume"};
  for (int k = 0; k < 3; ++k) {
    s.data[k] = s.group.open_dataset(names[k]);
    if (s.data[k].shape() != std::vector<hsize_t>{nt, np, nt, np})
      throw h5::Error(s.data[k].path() + " does not have the shape of the grid's axes");
  }
  s.fd = h5::posix_descriptor(s.group);
}

Brdf4DWriter::~Brdf4DWriter() {
  // A plane still being stored (an exception unwinds past the writer) finishes before the datasets close; its
  // failure, if any, is the lesser news.
  if (impl_ && impl_->storing.valid()) impl_->storing.wait();
}

void Brdf4DWriter::write_plane(const Plane4D& plane, std::function<void()> after) {
  Impl& s = *impl_;
  const std::size_t nt = s.axes.theta_deg.size(), np = s.axes.phi_deg.size(), lobe = nt * np;
  const double* src[3] = {plane.q, plane.rough, plane.volume};
  const int nthreads = s.storage.threads > 0 ? s.storage.threads : omp_get_max_threads();
  // The set the previous plane is not using: its last user, two planes back, was waited for below.
  const int set = s.next_set;
  const std::size_t nl = plane.n_lobes;
  std::vector<Chunk>& chunks = s.chunks[set];
  if (chunks.size() < 3 * nl) chunks.resize(3 * nl);
  s.lobes[set].assign(plane.lobes, plane.lobes + nl);
  bool finite = true;
#pragma omp parallel num_threads(nthreads) reduction(&& : finite)
  {
    std::vector<unsigned char> scratch;
    std::vector<float> narrow;
    Deflater deflater;
#pragma omp for schedule(dynamic, 1)
    for (long c = 0; c < static_cast<long>(3 * nl); ++c) {
      const std::size_t k = static_cast<std::size_t>(c) / nl, j = static_cast<std::size_t>(c) % nl;
      finite = encode(src[k] + j * lobe, lobe, s.storage.deflate_level, deflater, narrow, scratch, chunks[c]) && finite;
    }
  }
  s.wait();  // the previous plane is stored: its set is free, and its failure surfaces here
  if (!finite) throw std::runtime_error("internal error: a value of /brdf4d that float32 cannot hold");
  s.next_set = 1 - set;
  const hsize_t index = plane.theta_i_index;
  s.storing = std::async(std::launch::async, [&s, set, index, after = std::move(after)] {
    s.store(set, index);
    if (after) after();
  });
}

void Brdf4DWriter::wait() { impl_->wait(); }

void Brdf4DWriter::finish(const RhoSurfOnAxes& rho, const std::vector<double>& specular_albedo) {
  Impl& s = *impl_;
  s.wait();
  const hsize_t nt = s.axes.theta_deg.size(), np = s.axes.phi_deg.size();
  h5::Dataset d_rho = h5::write_dataset(s.group, "rho_surf", {nt, np}, rho.rho.data());
  d_rho.set_units("1");
  h5::attach_scale(d_rho, 0, s.theta_i);
  h5::attach_scale(d_rho, 1, s.phi_i);
  d_rho.set_attribute("description", "rho_surf(theta, phi) on the grid's axes, the input of the volume term");
  h5::Dataset d_spec = h5::write_dataset(s.group, "specular_albedo", {nt}, specular_albedo.data());
  d_spec.set_units("1");
  h5::attach_scale(d_spec, 0, s.theta_i);
  for (auto& d : s.data) d = h5::Dataset();
  s.theta_i = h5::Dataset();
  s.phi_i = h5::Dataset();
  s.theta_o = h5::Dataset();
  s.phi_o = h5::Dataset();
  s.group = h5::Group();
}

std::string check_brdf4d_chunks(const h5::Group& root, const Axes4D& axes, const std::vector<std::uint8_t>& planes_done,
                                std::uintmax_t file_bytes) {
  const hsize_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  if (planes_done.size() != nt) return "its plane records do not match the grid's axes";
  const char* names[3] = {"brdf4d/q", "brdf4d/terms/rough", "brdf4d/terms/volume"};
  for (const char* name : names) {
    const h5::Dataset d = root.open_dataset(name);
    for (hsize_t i = 0; i < nt; ++i)
      for (hsize_t j = 0; j < np; ++j) {
        const auto where = d.chunk_location({i, j, 0, 0});
        if (!where && planes_done[i])
          return "theta_i plane " + std::to_string(i) + " is recorded as written but chunk (" + std::to_string(i) +
                 ", " + std::to_string(j) + ") of /" + name + " is missing";
        if (where && (where->address > file_bytes || where->stored_bytes > file_bytes - where->address))
          return "chunk (" + std::to_string(i) + ", " + std::to_string(j) + ") of /" + name +
                 " lies past the end of the file";
      }
  }
  return "";
}

std::size_t Brdf4DWriter::raw_bytes() const { return impl_->raw; }
std::size_t Brdf4DWriter::stored_bytes() const { return impl_->stored; }

}  // namespace rb
