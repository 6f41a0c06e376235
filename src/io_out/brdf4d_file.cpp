#include "io_out/brdf4d_file.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <thread>
#include <mutex>
#include <deque>
#include <condition_variable>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "io_out/checkpoint_file.h"
#include "io_out/dataset_writing.h"
#include "io_out/groups.h"
#include "storage/background_sync.h"
#include "io_out/chunk_codec.h"
#include "parallel/threads.h"
#include "parallel/stopwatch.h"

namespace rb {

namespace {

// The datasets of /brdf4d in their order: q and the terms; the last two only with second order.
constexpr const char* kDatasetPaths[5] = {"q", "terms/rough", "terms/volume", "terms/second_order",
                                          "terms/second_order_stderr"};
int dataset_count(const h5::Group& brdf4d) { return brdf4d.exists("terms/second_order") ? 5 : 3; }

}  // namespace

struct Brdf4DWriter::Impl {
  Axes4D axes;
  Brdf4DStorage storage;
  h5::Group group;
  h5::Dataset theta_i, phi_i, theta_o, phi_o;
  h5::Dataset data[5];  // q, rough, volume, second_order, second_order_stderr
  int n_data = 3;       // 5 with second order
  std::size_t raw = 0, stored = 0;
  double store_seconds = 0;
  std::unique_ptr<BackgroundSync> sync;  // durability while the planes are written (fd taken on the caller's thread)
  std::vector<std::uint32_t> plane_sum;  // per theta_i plane: the sum of its stored chunks' checksums

  // The blocks handed over and not yet stored, in order, served by one thread (HDF5 is not thread-safe): at most
  // storage.queued_blocks wait; the caller encodes the next one meanwhile. Spent blocks are kept to encode into
  // again (their buffers only grow).
  struct Pending {
    EncodedBlock block;
    std::function<void(std::uint32_t)> after;
  };
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Pending> queue;
  std::vector<EncodedBlock> spare;
  bool busy = false, closing = false;
  std::exception_ptr failure;
  std::thread thread;  // started with the first block

  void store(const EncodedBlock& b) {
    std::size_t plane_bytes = 0;
    const hsize_t theta_i_index = b.theta_i_index;
    const std::size_t np = axes.phi_deg.size(), lobe = axes.theta_deg.size() * np, nl = b.lobes.size();
    for (std::size_t c = 0; c < n_data * nl; ++c) {
      const std::size_t k = c / nl, j = c % nl;
      const EncodedChunk& ch = b.chunks[c];
      data[k].write_chunk({theta_i_index, b.lobes[j], 0, 0}, ch.filter_mask, ch.data(), ch.size());
      stored += ch.size();
      raw += lobe * sizeof(float);
      plane_bytes += ch.size();
    }
    plane_sum[theta_i_index] += b.checksum;
    sync->wrote(plane_bytes);
  }
  void serve() {
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      changed.wait(lock, [&] { return !queue.empty() || closing; });
      if (queue.empty()) return;
      Pending job = std::move(queue.front());
      queue.pop_front();
      busy = true;
      const bool skip = failure != nullptr;  // after a failure nothing more is stored
      lock.unlock();
      std::exception_ptr error;
      if (!skip) {
        try {
          const auto t0 = std::chrono::steady_clock::now();
          store(job.block);
          if (job.after) job.after(plane_sum[job.block.theta_i_index]);
          store_seconds += seconds_since(t0);
        } catch (...) {
          error = std::current_exception();
        }
      }
      lock.lock();
      if (error && !failure) failure = error;
      if (spare.size() < static_cast<std::size_t>(std::max(storage.queued_blocks, 1)) + 1)
        spare.push_back(std::move(job.block));
      busy = false;
      changed.notify_all();
    }
  }
  EncodedBlock take_spare() {
    std::lock_guard<std::mutex> lock(mutex);
    if (spare.empty()) return {};
    EncodedBlock b = std::move(spare.back());
    spare.pop_back();
    return b;
  }
  void push(EncodedBlock block, std::function<void(std::uint32_t)> after) {
    std::unique_lock<std::mutex> lock(mutex);
    const std::size_t depth = static_cast<std::size_t>(std::max(storage.queued_blocks, 1));
    changed.wait(lock, [&] { return queue.size() + (busy ? 1 : 0) < depth || failure; });
    if (failure) std::rethrow_exception(failure);
    queue.push_back({std::move(block), std::move(after)});
    if (!thread.joinable()) thread = std::thread([this] { serve(); });
    changed.notify_all();
  }
  void wait() {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait(lock, [&] { return (queue.empty() && !busy) || !thread.joinable(); });
    if (failure) {
      std::exception_ptr f = failure;
      failure = nullptr;  // reported once
      std::rethrow_exception(f);
    }
  }
  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      closing = true;
    }
    changed.notify_all();
    if (thread.joinable()) thread.join();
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
  s.theta_i = write_scale_1d(s.group, "theta_i_deg", axes.theta_deg, "deg");
  s.phi_i = write_scale_1d(s.group, "phi_i_deg", axes.phi_deg, "deg");
  s.theta_o = write_scale_1d(s.group, "theta_o_deg", axes.theta_deg, "deg");
  s.phi_o = write_scale_1d(s.group, "phi_o_deg", axes.phi_deg, "deg");
  const hsize_t nt = axes.theta_deg.size(), np = axes.phi_deg.size();
  h5::DatasetOptions opt;
  opt.chunk = {1, 1, nt, np};
  opt.deflate_level = static_cast<unsigned>(std::max(storage.deflate_level, 0));
  opt.shuffle = storage.deflate_level > 0;
  s.group.create_group("terms");
  s.n_data = storage.second_order ? 5 : 3;
  for (int k = 0; k < s.n_data; ++k) {
    s.data[k] = h5::create_dataset(s.group, kDatasetPaths[k], {nt, np, nt, np}, "float32", opt);
    s.data[k].set_units("sr^-1");
    h5::attach_scale(s.data[k], 0, s.theta_i);
    h5::attach_scale(s.data[k], 1, s.phi_i);
    h5::attach_scale(s.data[k], 2, s.theta_o);
    h5::attach_scale(s.data[k], 3, s.phi_o);
  }
  s.data[0].set_attribute("description", storage.second_order
                                             ? "luminance coefficient (BRDF) without the specular delta term, rough + "
                                               "volume + second_order"
                                             : "luminance coefficient (BRDF) without the specular delta term, rough + volume");
  if (storage.second_order) {
    s.data[3].set_attribute("description",
                            "second-order inter-facet term g_i g_o A q_2, interpolated from /brdf4d/second_order_field "
                            "(docs/second-order.md, Grids); included in q");
    s.data[4].set_attribute("description", "standard error of second_order (one standard deviation, statistical)");
  }
  s.sync = std::make_unique<BackgroundSync>(h5::posix_descriptor(s.group));
  s.plane_sum.assign(nt, 0);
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
  s.n_data = storage.second_order ? 5 : 3;
  if (dataset_count(s.group) != s.n_data)
    throw h5::Error(s.group.path() + (storage.second_order ? " has no second-order term" : " has a second-order term"));
  for (int k = 0; k < s.n_data; ++k) {
    s.data[k] = s.group.open_dataset(kDatasetPaths[k]);
    if (s.data[k].shape() != std::vector<hsize_t>{nt, np, nt, np})
      throw h5::Error(s.data[k].path() + " does not have the shape of the grid's axes");
  }
  s.sync = std::make_unique<BackgroundSync>(h5::posix_descriptor(s.group));
  s.plane_sum.assign(nt, 0);
}

Brdf4DWriter::~Brdf4DWriter() {
  // The blocks still queued (an exception unwinds past the writer) are stored before the datasets close; their
  // failure, if any, is the lesser news.
  if (impl_) impl_->stop();
}

void encode_brdf4d_block(const Plane4D& plane, const Axes4D& axes, const Brdf4DStorage& storage, EncodedBlock& out) {
  const std::size_t nt = axes.theta_deg.size(), np = axes.phi_deg.size(), lobe = nt * np;
  const double* src[5] = {plane.q, plane.rough, plane.volume, plane.second_order, plane.second_order_stderr};
  const std::size_t nd = storage.second_order ? 5 : 3;
  if (nd == 5 && !(plane.second_order && plane.second_order_stderr))
    throw std::logic_error("a plane without the second order that /brdf4d stores");
  const int nthreads = resolve_threads(storage.threads);
  const std::size_t nl = plane.n_lobes;
  out.theta_i_index = plane.theta_i_index;
  out.last_of_plane = plane.last_of_plane;
  out.specular_albedo = plane.specular_albedo[0];
  out.second_order_worst = plane.second_order_worst_relative_std_error;
  out.lobes.assign(plane.lobes, plane.lobes + nl);
  out.chunks.resize(nd * nl);
  bool finite = true;
  std::uint32_t checksum = 0;  // a sum: the same in any order
#pragma omp parallel num_threads(nthreads) reduction(&& : finite) reduction(+ : checksum)
  {
    ChunkEncoder encoder;
#pragma omp for schedule(dynamic, 1)
    for (long c = 0; c < static_cast<long>(nd * nl); ++c) {
      const std::size_t k = static_cast<std::size_t>(c) / nl, j = static_cast<std::size_t>(c) % nl;
      EncodedChunk& chunk = out.chunks[c];
      finite = encoder.encode(src[k] + j * lobe, lobe, StoredType::float32, storage.deflate_level, chunk) && finite;
      checksum += brdf4d_chunk_checksum(static_cast<int>(k), out.lobes[j], chunk.data(), chunk.size());
    }
  }
  out.checksum = checksum;
  if (!finite) throw std::runtime_error("internal error: a value of /brdf4d that float32 cannot hold");
}

namespace {
template <class T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
T take(const std::string& s, std::size_t& at) {
  if (s.size() - at < sizeof(T)) throw std::runtime_error("a 4D block message cut short");
  T v;
  std::memcpy(&v, s.data() + at, sizeof v);
  at += sizeof v;
  return v;
}
}  // namespace

void EncodedBlock::serialise(std::string& s) const {
  s.clear();
  std::size_t bytes = 0;
  for (const EncodedChunk& c : chunks) bytes += c.size() + 12;
  s.reserve(64 + 8 * lobes.size() + bytes);
  put(s, static_cast<std::uint64_t>(theta_i_index));
  put(s, static_cast<std::uint64_t>(last_of_plane));
  put(s, specular_albedo);
  put(s, second_order_worst);
  put(s, checksum);
  put(s, static_cast<std::uint64_t>(lobes.size()));
  for (hsize_t l : lobes) put(s, static_cast<std::uint64_t>(l));
  put(s, static_cast<std::uint64_t>(chunks.size()));
  for (const EncodedChunk& c : chunks) {
    put(s, c.filter_mask);
    put(s, static_cast<std::uint64_t>(c.size()));
    s.append(reinterpret_cast<const char*>(c.data()), c.size());
  }
}

void EncodedBlock::parse(const std::string& s) {
  EncodedBlock& b = *this;
  b.lobes.clear();
  std::size_t at = 0;
  b.theta_i_index = take<std::uint64_t>(s, at);
  b.last_of_plane = take<std::uint64_t>(s, at) != 0;
  b.specular_albedo = take<double>(s, at);
  b.second_order_worst = take<double>(s, at);
  b.checksum = take<std::uint32_t>(s, at);
  const std::uint64_t nl = take<std::uint64_t>(s, at);
  if (nl > (s.size() - at) / 8) throw std::runtime_error("a 4D block message with too many lobes");
  for (std::uint64_t j = 0; j < nl; ++j) b.lobes.push_back(take<std::uint64_t>(s, at));
  const std::uint64_t nc = take<std::uint64_t>(s, at);
  if (nc > (s.size() - at) / 12) throw std::runtime_error("a 4D block message with too many chunks");
  b.chunks.resize(nc);
  for (EncodedChunk& c : b.chunks) {
    c.filter_mask = take<std::uint32_t>(s, at);
    const std::uint64_t n = take<std::uint64_t>(s, at);
    if (n > s.size() - at) throw std::runtime_error("a 4D block message cut short");
    std::memcpy(c.reserve(n), s.data() + at, n);
    c.resize(n);
    at += n;
  }
}

void Brdf4DWriter::write_plane(const Plane4D& plane, std::function<void(std::uint32_t)> after) {
  Impl& s = *impl_;
  EncodedBlock block = s.take_spare();
  encode_brdf4d_block(plane, s.axes, s.storage, block);
  s.push(std::move(block), std::move(after));
}

void Brdf4DWriter::write_encoded(EncodedBlock block, std::function<void(std::uint32_t)> after) {
  Impl& s = *impl_;
  if (block.chunks.size() != block.lobes.size() * static_cast<std::size_t>(s.n_data))
    throw std::runtime_error("a 4D block whose chunks do not match its lobes");
  s.push(std::move(block), std::move(after));
}

void Brdf4DWriter::wait() { impl_->wait(); }

EncodedBlock Brdf4DWriter::spare_block() { return impl_->take_spare(); }

void Brdf4DWriter::finish(const RhoSurfOnAxes& rho, const std::vector<double>& specular_albedo,
                          const SecondOrderField* second_order_field, double second_order_worst_relative_stderr) {
  Impl& s = *impl_;
  s.wait();
  s.sync->finish("the grid " + s.group.path() + " to disk");
  const hsize_t nt = s.axes.theta_deg.size(), np = s.axes.phi_deg.size();
  h5::Dataset d_rho = h5::write_dataset(s.group, "rho_surf", {nt, np}, rho.rho.data());
  d_rho.set_units("1");
  h5::attach_scale(d_rho, 0, s.theta_i);
  h5::attach_scale(d_rho, 1, s.phi_i);
  d_rho.set_attribute("description", "rho_surf(theta, phi) on the grid's axes, the input of the volume term");
  h5::Dataset d_spec = h5::write_dataset(s.group, "specular_albedo", {nt}, specular_albedo.data());
  d_spec.set_units("1");
  h5::attach_scale(d_spec, 0, s.theta_i);
  if (second_order_field) {
    write_second_order_field_group(s.group, *second_order_field, true);
    if (s.n_data == 5) {
      s.data[3].set_attribute("worst_relative_stderr", second_order_worst_relative_stderr);
      s.data[3].set_attribute("nodes_at_budget",
                              static_cast<std::int64_t>(second_order_field->report().nodes_at_budget));
    }
  }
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
  const h5::Group g = root.open_group("brdf4d");
  for (int k = 0; k < dataset_count(g); ++k) {
    const std::string name = std::string("brdf4d/") + kDatasetPaths[k];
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

std::uint32_t brdf4d_chunk_checksum(int dataset, hsize_t lobe, const void* bytes, std::size_t size) {
  const std::string key = "brdf4d/" + std::to_string(dataset) + "/" + std::to_string(lobe);
  return record_checksum(key, bytes, size);
}

std::uint32_t stored_plane_checksum(const h5::Group& root, const Axes4D& axes, hsize_t theta_i, int fd) {
  const hsize_t np = axes.phi_deg.size();
  const h5::Group g = root.open_group("brdf4d");
  std::uint32_t sum = 0;
  std::vector<unsigned char> bytes;
  for (int k = 0; k < dataset_count(g); ++k) {
    const std::string name = std::string("brdf4d/") + kDatasetPaths[k];
    const h5::Dataset d = root.open_dataset(name);
    for (hsize_t j = 0; j < np; ++j) {
      const auto where = d.chunk_location({theta_i, j, 0, 0});
      if (!where) return ~sum;  // a missing chunk cannot give the recorded sum (the caller compares)
      bytes.resize(static_cast<std::size_t>(where->stored_bytes));
      std::size_t got = 0;
      while (got < bytes.size()) {
        const ssize_t n = ::pread(fd, bytes.data() + got, bytes.size() - got, static_cast<off_t>(where->address + got));
        if (n <= 0) throw h5::Error("cannot read chunk (" + std::to_string(theta_i) + ", " + std::to_string(j) + ") of /" +
                                    name + " of the checkpoint");
        got += static_cast<std::size_t>(n);
      }
      sum += brdf4d_chunk_checksum(k, j, bytes.data(), bytes.size());
    }
  }
  return sum;
}

std::size_t Brdf4DWriter::raw_bytes() const { return impl_->raw; }
std::size_t Brdf4DWriter::stored_bytes() const { return impl_->stored; }
double Brdf4DWriter::store_seconds() const { return impl_->store_seconds; }

}  // namespace rb
