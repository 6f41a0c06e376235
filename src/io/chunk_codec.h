#pragma once
// The bytes of one compressed float32 chunk exactly as HDF5's shuffle filter followed by its deflate filter would
// store them, produced without HDF5's (single-threaded) pipeline so that the 4D grid writer (io/brdf4d_file.cpp)
// can encode the chunks of a plane in parallel and hand them to H5Dwrite_chunk.
//
// Why a deflate encoder of our own: float32 values of a BRDF have three near-random mantissa bytes and one
// compressible byte (sign, exponent, top mantissa bit). After the shuffle filter these are four byte planes; only
// the last one, and a mantissa plane that is mostly zero (a vanishing term), is worth compressing. zlib spent
// ~1.3 CPU-s of a 2-deg grid (787 MB) switching strategies inside one stream; the stream written here is a
// plain RFC 1950 zlib stream of deflate blocks (RFC 1951) that any inflater (zlib, HDF5, h5py) decodes:
//   - planes that do not compress: stored blocks (a copy);
//   - the others: one block with the fixed Huffman codes of RFC 1951 section 3.2.6 and run-length matches at
//     distance 1 (each run: its first byte as a literal, the repeats as matches of length 3..258).
// Fixed codes cost more bits per symbol than zlib's dynamic ones on the exponent plane (measured on a 2-deg
// grid: see docs/grid4d.md), but need no statistics pass and no tables per chunk.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rb {

// float32 conversion and HDF5's 4-byte shuffle in one pass: out[k * n + e] = byte k (little-endian) of
// float(in[e]), k = 0..3. Returns false if any converted value is not finite (NaN, infinite, or a double beyond
// float's range). out must hold 4 n bytes.
bool narrow_and_shuffle4(const double* in, std::size_t n, unsigned char* out);

// A zlib stream of the `planes` byte planes of `plane_bytes` bytes each, stored contiguously in `data`, in that
// order: plane k is run-length coded if rle[k], else stored. Appends nothing else; `out` is replaced. The stream
// ends with the Adler-32 of all planes_x_plane_bytes input bytes, as RFC 1950 requires.
void zlib_planes(const unsigned char* data, std::size_t plane_bytes, int planes, const bool* rle,
                 std::vector<unsigned char>& out);

// True if a mantissa byte plane is worth run-length coding: more than a quarter of its bytes are zero (a term that
// vanishes over part of the lobe). The exponent plane of a shuffled float32 chunk is always coded.
bool plane_is_compressible(const unsigned char* plane, std::size_t n);

}  // namespace rb
