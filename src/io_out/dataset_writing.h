#pragma once
// Two steps every writer of computed values shares: refusing a non-finite value (NaN or infinity there is an
// internal error, never stored), and a 1-D dataset with its units (an axis: also a dimension scale).
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "storage/hdf5.h"

namespace rb {

// Throws std::runtime_error naming `what` if any value of v is NaN or infinite.
inline void require_finite(const std::vector<double>& v, const char* what) {
  for (const double x : v)
    if (!std::isfinite(x)) throw std::runtime_error(std::string("internal error: non-finite value in ") + what);
}

// g/name = v (float64) with its `units` attribute.
inline h5::Dataset write_1d(const h5::Group& g, const std::string& name, std::span<const double> v,
                            const std::string& units) {
  h5::Dataset d = h5::write_dataset(g, name, {v.size()}, v.data());
  d.set_units(units);
  return d;
}

// The same, made a dimension scale named `name` (an axis).
inline h5::Dataset write_scale_1d(const h5::Group& g, const std::string& name, std::span<const double> v,
                                  const std::string& units) {
  h5::Dataset d = write_1d(g, name, v, units);
  h5::make_scale(d, name);
  return d;
}

}  // namespace rb
