#pragma once
// The 4D grid's planes over the ranks of a distributed run (docs/scaling.md): every rank computes the planes it
// owns and encodes their chunks itself; rank 0, the one writer, receives the encoded blocks and stores them with
// its own (H5Dwrite_chunk through Brdf4DWriter, in its checkpoint). The planes not yet stored are dealt
// cyclically (neighbouring planes cost alike), so the ranks hand over their k-th blocks together: one exchange
// per block. A stop request is agreed at the exchanges that end a plane: every rank stops after the same plane,
// whose blocks rank 0 has stored. The file is the serial run's, bit for bit: the chunks' bytes do not depend on
// who encodes them, and a chunk's place in the file is its own.
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "io_out/brdf4d_file.h"
#include "parallel/ranks.h"
#include "plan/grid4d_job.h"

namespace rb {

// Where rank 0 keeps the blocks: the file's sink, which also takes blocks encoded elsewhere.
class EncodedBlockSink : public Grid4DSink {
 public:
  virtual void write_encoded(EncodedBlock block) = 0;
  // A block to parse a received one into (its buffers those of a block stored already, when there is one).
  virtual EncodedBlock spare_block() { return {}; }
};

class SharedGrid4DSink final : public Grid4DSink {
 public:
  // `local`: rank 0's sink (null on the other ranks); `stored`: per theta_i plane, stored already (rank 0's
  // records; the others receive them here). `job_stop`: this process's stop request.
  SharedGrid4DSink(const RankGroup& ranks, const Axes4D& axes, const Brdf4DStorage& storage, EncodedBlockSink* local,
                   const std::atomic<bool>* job_stop);
  bool has_plane(std::size_t i) const override { return !mine_[i]; }
  void write(const Plane4D& block) override;
  void drain() override;
  void done() override;
  const std::atomic<bool>* agreed_stop() const override { return &stop_now_; }
  std::size_t planes_stored_before() const { return stored_before_; }
  double exchange_seconds() const { return exchange_seconds_; }  // in the exchanges (waits included)
  double encode_seconds() const { return encode_seconds_; }      // encoding this rank's blocks
  std::size_t bytes_received() const { return bytes_received_; }

 private:
  // One exchange: this rank's block (or nothing), then the agreement on stopping.
  void exchange(bool has_block, bool at_plane_end, bool finished);
  const RankGroup& ranks_;
  Axes4D axes_;
  Brdf4DStorage storage_;
  EncodedBlockSink* local_;
  const std::atomic<bool>* job_stop_;
  std::vector<char> mine_;  // per plane: computed by this rank in this run
  std::size_t stored_before_ = 0;
  EncodedBlock buffer_;
  std::string message_;                 // this rank's serialised block (capacity kept)
  std::vector<std::string> received_;   // rank 0: the blocks of an exchange (capacity kept)
  bool stop_agreed_ = false;
  bool all_done_ = false;
  std::atomic<bool> stop_now_{false};
  double exchange_seconds_ = 0, encode_seconds_ = 0;
  std::size_t bytes_received_ = 0;
};

}  // namespace rb
