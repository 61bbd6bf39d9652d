// Private to src/io/npy: the header of a NumPy .npy file (format 1.0–3.0, C order, '<f4'/'<f8').
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"

namespace keyrig::io::npy_detail {

struct NpyArray {
  std::vector<long long> shape;
  size_t element_bytes = 0;  // 4 or 8
  size_t data_start = 0;     // byte offset of the first element
};

// Parses and checks the header (magic, version, dtype, order, shape, file size against
// limits.max_file_bytes). Errors name `name`: Parse for a bad header, Format for a wrong dtype or
// order, Unsupported for a format version, Limit for a too large file or dimension.
Result<NpyArray> parse_npy_header(std::span<const std::byte> bytes, const std::string& name, const Limits& limits);

// True when the file holds at least `count` elements after the header.
bool npy_has_elements(std::span<const std::byte> bytes, const NpyArray& array, size_t count);

// Element `index` (C order) as a double.
double npy_element(std::span<const std::byte> bytes, const NpyArray& array, size_t index);

}  // namespace keyrig::io::npy_detail
