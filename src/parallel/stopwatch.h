#pragma once
// Elapsed wall time for the run reports (stage timings in summaries and files): a monotonic clock, in seconds.
#include <chrono>

namespace rb {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace rb
