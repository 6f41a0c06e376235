#pragma once
// The optional group /brdf4d of a result file (schemas/output-layout.json): the 4D grid of grids/brdf_grid4d.h,
// written plane by plane as it is computed.
//
//   /brdf4d/q, /brdf4d/terms/rough, /brdf4d/terms/volume (and, with second order, terms/second_order and
//       terms/second_order_stderr)   float32 (n_theta, n_phi, n_theta, n_phi), sr^-1,
//       dimensions (theta_i_deg, phi_i_deg, theta_o_deg, phi_o_deg) with dimension scales; one chunk per lobe
//       (1, 1, n_theta, n_phi): what a user reads for one incidence direction; shuffle + deflate.
//   /brdf4d/theta_i_deg, phi_i_deg, theta_o_deg, phi_o_deg   float64 axes (deg)
//   /brdf4d/rho_surf           float64 (n_theta, n_phi): rho_surf(theta, phi) on the axes (the volume term's input)
//   /brdf4d/specular_albedo    float64 (n_theta): alpha_s rho_s(theta_i)
//
// Chunks are shuffled and deflated here, in parallel over the lobes of a plane (io_out/chunk_codec.h; zlib for levels
// 2-9), and stored with H5Dwrite_chunk: HDF5's own filter pipeline is single-threaded and would be the
// bottleneck. The bytes are exactly what HDF5's shuffle + deflate filters produce, so every HDF5 reader decodes
// them. Storing runs on a thread of its own, queued_blocks blocks behind at most: while plane i is stored (and the
// kernel is asked to make it durable, storage/background_sync.h), plane i + 1 is computed and encoded. The chunks
// are stored in the order they are handed over; their place in the file is their own.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "grids/brdf_grid4d.h"
#include "grids/second_order_field.h"
#include "io_out/chunk_codec.h"
#include "storage/hdf5.h"

namespace rb {

struct Brdf4DStorage {
  int deflate_level = 1;  // zlib level: 1 fast (exponent bytes only, see encode), 2..9 all bytes; 0 uncompressed
  int threads = 0;        // compression threads (<= 0: OpenMP's default)
  // Also /brdf4d/terms/second_order and second_order_stderr (every plane then brings Plane4D::second_order).
  bool second_order = false;
  // Blocks that may wait to be stored while the next one is encoded (memory: one block each). 1 for a single
  // process; rank 0 of a distributed run takes a block from every rank per exchange.
  int queued_blocks = 1;
};

// One block of a theta_i plane with its chunks encoded (no HDF5 involved): what Brdf4DWriter stores, and what a
// rank of a distributed run sends to rank 0 (io_out/shared_grid4d.h). chunks: n_data per lobe, dataset-major
// (q, rough, volume[, second_order, its standard error]).
struct EncodedBlock {
  std::size_t theta_i_index = 0;
  bool last_of_plane = true;
  double specular_albedo = 0;  // alpha_s rho_s(theta_i)
  double second_order_worst = 0;  // Plane4D::second_order_worst_relative_std_error
  std::vector<hsize_t> lobes;
  std::vector<EncodedChunk> chunks;
  // The sum of brdf4d_chunk_checksum over the chunks (made where they are encoded, in parallel: the writer's
  // thread only stores).
  std::uint32_t checksum = 0;
  // Into `out` (replaced; its capacity kept: a loop of large blocks then costs no fresh pages).
  void serialise(std::string& out) const;
  // From serialised bytes into this block (its buffers reused). Throws std::runtime_error on bytes that are no
  // serialised block.
  void parse(const std::string& bytes);
};

// Encodes a block's chunks in parallel (storage.threads), into `out`'s buffers (kept between blocks). Throws
// std::runtime_error on a value that float32 cannot hold (NaN, infinite, too large).
void encode_brdf4d_block(const Plane4D& block, const Axes4D& axes, const Brdf4DStorage& storage, EncodedBlock& out);

class Brdf4DWriter {
 public:
  // Creates the group and its datasets under `root`. Throws h5::Error on failure.
  Brdf4DWriter(const h5::Group& root, const Axes4D& axes, const Brdf4DStorage& storage);
  // Opens the group and datasets an earlier writer created under `root` (a resumed checkpoint,
  // io_out/checkpoint_file.h) to write the planes it did not. The axes and storage must be the earlier ones (the
  // checkpoint's fingerprint sees to it); Error if the datasets are missing or their shapes differ.
  struct Reopen {};
  Brdf4DWriter(Reopen, const h5::Group& root, const Axes4D& axes, const Brdf4DStorage& storage);
  ~Brdf4DWriter();
  Brdf4DWriter(const Brdf4DWriter&) = delete;
  Brdf4DWriter& operator=(const Brdf4DWriter&) = delete;

  // Writes one theta_i plane (any order, each once): encodes its chunks now, in parallel, and stores them on the
  // writer's thread, then runs `after` there (what must follow the chunks on disk, e.g. a checkpoint's record
  // of the plane). Returns once the chunks are encoded, before they are stored; the plane's arrays are not used
  // after the return. Until wait() or finish(), only the writer's thread may call HDF5: the caller must not.
  // Throws std::runtime_error on a value that float32 cannot hold (NaN, infinite, too large); a failure of the
  // previous plane's storing is rethrown here (or by wait / finish).
  // `after` is given the plane's checksum: the sum of brdf4d_chunk_checksum over every chunk stored for it.
  void write_plane(const Plane4D& plane, std::function<void(std::uint32_t)> after = {});
  // A block whose buffers a stored one left (or an empty one), to encode or parse into.
  EncodedBlock spare_block();
  // The same for a block encoded already (by encode_brdf4d_block, here or on another rank).
  void write_encoded(EncodedBlock block, std::function<void(std::uint32_t)> after = {});
  // Waits until every plane handed over is stored and its `after` has run; rethrows their failure.
  void wait();
  // wait(), then rho_surf on the axes, the specular albedo and, with second order, /brdf4d/second_order_field and
  // the term's summary (its largest standard error relative to the first-order q over the cells, the field's
  // nodes at the path budget); closes the datasets.
  void finish(const RhoSurfOnAxes& rho, const std::vector<double>& specular_albedo,
              const SecondOrderField* second_order_field = nullptr, double second_order_worst_relative_stderr = 0);

  std::size_t raw_bytes() const;     // float32 bytes of the written cells (all three datasets)
  std::size_t stored_bytes() const;  // bytes after compression
  double store_seconds() const;      // the writer's thread storing chunks and running `after`

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What is wrong with the /brdf4d under `root` that an earlier writer left (a checkpoint to resume), or "" if
// nothing: every chunk in the index of q and its terms must lie within the file's first `file_bytes` bytes,
// and every lobe of a theta_i plane recorded as written (planes_done[i] != 0) must have its three chunks. Reads
// the whole chunk index, so a damaged index node throws h5::Error here rather than in the middle of the run.
std::string check_brdf4d_chunks(const h5::Group& root, const Axes4D& axes, const std::vector<std::uint8_t>& planes_done,
                                std::uintmax_t file_bytes);

// The checksum of one stored chunk (its bytes as in the file) of dataset k (0 q, 1 rough, 2 volume, 3 second_order,
// 4 its standard error) and lobe phi_i.
std::uint32_t brdf4d_chunk_checksum(int dataset, hsize_t lobe, const void* bytes, std::size_t size);

// The checksum of theta_i plane `theta_i` as stored in the file behind `fd` (its chunks read back raw, through the
// chunk index under `root`): what write_plane gave `after` when the plane was written intact.
std::uint32_t stored_plane_checksum(const h5::Group& root, const Axes4D& axes, hsize_t theta_i, int fd);

}  // namespace rb
