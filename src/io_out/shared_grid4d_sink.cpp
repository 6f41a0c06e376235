#include "io_out/shared_grid4d_sink.h"

#include <chrono>
#include <stdexcept>

#include "grids/interrupt.h"
#include "parallel/stopwatch.h"

namespace rb {

SharedGrid4DSink::SharedGrid4DSink(const RankGroup& ranks, const Axes4D& axes, const Brdf4DStorage& storage,
                                   EncodedBlockSink* local, const std::atomic<bool>* job_stop)
    : ranks_(ranks), axes_(axes), storage_(storage), local_(local), job_stop_(job_stop) {
  const std::size_t nt = axes.theta_deg.size();
  std::string stored(nt, '\0');
  if (ranks.is_root())
    for (std::size_t i = 0; i < nt; ++i) stored[i] = local->has_plane(i) ? 1 : 0;
  stored = ranks.broadcast(stored);
  if (stored.size() != nt) throw std::runtime_error("4D grid: the plane records of rank 0 do not match the axes");
  mine_.assign(nt, 0);
  std::size_t position = 0;  // among the planes still to compute
  for (std::size_t i = 0; i < nt; ++i) {
    if (stored[i]) {
      ++stored_before_;
      continue;
    }
    mine_[i] = ranks.owns(position++) ? 1 : 0;
  }
}

void SharedGrid4DSink::write(const Plane4D& block) {
  const auto t0 = std::chrono::steady_clock::now();
  if (local_) {
    local_->write(block);  // encoded here, stored on the writer's thread
  } else {
    encode_brdf4d_block(block, axes_, storage_, buffer_);
    buffer_.serialise(message_);
  }
  encode_seconds_ += seconds_since(t0);
  exchange(!local_, block.last_of_plane, false);
}

void SharedGrid4DSink::exchange(bool has_block, bool at_plane_end, bool finished) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!has_block) message_.clear();
  ranks_.gather_to_root(message_, received_);
  for (std::size_t r = 1; r < received_.size(); ++r) {
    if (received_[r].empty()) continue;
    bytes_received_ += received_[r].size();
    EncodedBlock block = local_->spare_block();
    block.parse(received_[r]);
    local_->write_encoded(std::move(block));
  }
  // The agreement: a stop requested anywhere is kept; it takes effect once every rank is at a plane's end.
  const std::vector<std::string> states = ranks_.all_gather(
      std::string{static_cast<char>(stop_requested(job_stop_)), static_cast<char>(at_plane_end || finished),
                  static_cast<char>(finished)});
  bool all_at_end = true;
  all_done_ = true;
  for (const std::string& s : states) {
    stop_agreed_ = stop_agreed_ || s[0] != 0;
    all_at_end = all_at_end && s[1] != 0;
    all_done_ = all_done_ && s[2] != 0;
  }
  if (stop_agreed_ && all_at_end) stop_now_ = true;
  exchange_seconds_ += seconds_since(t0);
}

void SharedGrid4DSink::drain() {
  if (local_) local_->drain();
}

void SharedGrid4DSink::done() {
  // The other ranks may have a plane more (the last round): take part in their exchanges until all are done.
  while (!all_done_ && !stop_now_) exchange(false, true, true);
  if (local_) local_->drain();
}

}  // namespace rb
