#pragma once
// Interruption of long computations (docs/checkpoints.md). A computation that can be resumed checks a stop
// request between its units of work (an r-table cell of second order, a theta_i plane of the 4D grid): once it
// is set, no new unit starts, the running ones finish and are recorded, and the computation throws Interrupted.
// The request is a plain atomic flag, so that a signal handler may set it (std::atomic<bool> is lock-free).
#include <atomic>
#include <stdexcept>

namespace rb {

// Thrown by a computation that stopped early on request; what() says where. Everything finished before is
// recorded by the computation's checkpoint hooks.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// True if `flag` is given and set. Relaxed: the flag carries no data, only "stop soon".
inline bool stop_requested(const std::atomic<bool>* flag) {
  return flag != nullptr && flag->load(std::memory_order_relaxed);
}

}  // namespace rb
