#pragma once
// A parallel loop over independent items shared by the ranks of a run (parallel/ranks.h): item k is computed by
// rank k mod size, on `threads` OpenMP threads there, and every rank ends with every value. Each value must
// depend on its item alone (then the result is the same for any number of ranks and threads). Collective when
// `ranks` is distributed; a plain OpenMP loop otherwise.
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "parallel/ranks.h"
#include "parallel/threads.h"

namespace rb {

// f(k) -> a fixed number `width` of doubles, written to out + width * k (out holds width * n doubles).
template <class F>
void shared_map(const RankGroup* ranks, long n, int width, int threads, double* out, const F& f) {
  const int nthreads = resolve_threads(threads);
  if (!ranks || !ranks->distributed()) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
    for (long k = 0; k < n; ++k) f(k, out + static_cast<std::size_t>(width) * k);
    return;
  }
  const long size = ranks->size(), rank = ranks->rank();
  const long mine = n > rank ? (n - rank + size - 1) / size : 0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (long j = 0; j < mine; ++j) {
    const long k = rank + j * size;
    f(k, out + static_cast<std::size_t>(width) * k);
  }
  std::string bytes(static_cast<std::size_t>(mine) * width * sizeof(double), '\0');
  for (long j = 0; j < mine; ++j)
    std::memcpy(bytes.data() + static_cast<std::size_t>(j) * width * sizeof(double),
                out + static_cast<std::size_t>(width) * (rank + j * size), width * sizeof(double));
  const std::vector<std::string> all = ranks->all_gather(bytes);
  for (long r = 0; r < size; ++r) {
    const long theirs = n > r ? (n - r + size - 1) / size : 0;
    if (all[r].size() != static_cast<std::size_t>(theirs) * width * sizeof(double))
      throw std::runtime_error("shared_map: a rank sent the wrong number of values");
    for (long j = 0; j < theirs; ++j)
      std::memcpy(out + static_cast<std::size_t>(width) * (r + j * size),
                  all[r].data() + static_cast<std::size_t>(j) * width * sizeof(double), width * sizeof(double));
  }
}

}  // namespace rb
