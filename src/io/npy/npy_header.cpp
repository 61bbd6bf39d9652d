#include "io/npy/npy_header.hpp"

#include <algorithm>
#include <cstring>
#include <regex>
#include <string>
#include <vector>

namespace keyrig::io::npy_detail {

Result<NpyArray> parse_npy_header(std::span<const std::byte> bytes, const std::string& name, const Limits& limits) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t n = bytes.size();
  auto fail = [&](ErrorCode code, const std::string& msg) { return make_error(code, msg, name); };
  if (n > limits.max_file_bytes) return fail(ErrorCode::Limit, "file too large");
  if (n < 10 || std::memcmp(b, "\x93NUMPY", 6) != 0) return fail(ErrorCode::Parse, "not a NumPy .npy file (no \\x93NUMPY magic)");
  const int major = b[6];
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = static_cast<size_t>(b[8]) | (static_cast<size_t>(b[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (n < 12) return fail(ErrorCode::Parse, "truncated .npy header");
    header_len = static_cast<size_t>(b[8]) | (static_cast<size_t>(b[9]) << 8) | (static_cast<size_t>(b[10]) << 16) |
                 (static_cast<size_t>(b[11]) << 24);
    header_start = 12;
  } else {
    return fail(ErrorCode::Unsupported, "NumPy format version " + std::to_string(major) + " is not supported (1–3 are)");
  }
  if (header_len > 65536 || header_start + header_len > n) return fail(ErrorCode::Parse, "truncated .npy header");
  const std::string header(reinterpret_cast<const char*>(b + header_start), header_len);
  std::smatch m;
  if (!std::regex_search(header, m, std::regex(R"('descr'\s*:\s*'([^']*)')")))
    return fail(ErrorCode::Parse, "the .npy header has no 'descr'");
  const std::string descr = m[1];
  if (descr != "<f4" && descr != "<f8")
    return fail(ErrorCode::Format, "dtype '" + descr + "' is not supported (expected '<f4' or '<f8', little-endian floats)");
  if (!std::regex_search(header, m, std::regex(R"('fortran_order'\s*:\s*(True|False))")))
    return fail(ErrorCode::Parse, "the .npy header has no 'fortran_order'");
  if (m[1] == "True") return fail(ErrorCode::Format, "Fortran-order arrays are not supported (save with C order)");
  if (!std::regex_search(header, m, std::regex(R"('shape'\s*:\s*\(([^)]*)\))")))
    return fail(ErrorCode::Parse, "the .npy header has no 'shape'");
  NpyArray a;
  // A tuple of non-negative integers, "(900, 17, 3)" or "(900,)": every comma-separated entry is
  // digits only (Python 2 wrote "900L"), but for one empty entry after the last comma (a "-1" or "900.5" used to be read
  // as 1, or as 900 and 5).
  const std::string dims = m[1];
  std::vector<std::string> entries;
  for (size_t begin = 0;;) {
    const size_t end = std::min(dims.find(',', begin), dims.size());
    const size_t first = dims.find_first_not_of(" \t", begin);
    entries.push_back(first < end ? dims.substr(first, dims.find_last_not_of(" \t", end - 1) - first + 1) : "");
    if (end == dims.size()) break;
    begin = end + 1;
  }
  if (entries.size() == 1 && entries[0].empty()) entries.clear();        // "()"
  if (entries.size() > 1 && entries.back().empty()) entries.pop_back();  // "(900,)"; "(,)" stays bad
  for (std::string d : entries) {
    if (d.size() > 1 && d.back() == 'L') d.pop_back();  // Python 2's long integers: (900L, 17L, 3L)
    if (d.empty() || d.find_first_not_of("0123456789") != std::string::npos)
      return fail(ErrorCode::Format, "the .npy shape '(" + dims + ")' is not a tuple of non-negative integers");
    if (d.size() > 12) return fail(ErrorCode::Limit, "array dimension too large");
    a.shape.push_back(std::stoll(d));
  }
  a.element_bytes = descr == "<f4" ? 4 : 8;
  a.data_start = header_start + header_len;
  return a;
}

bool npy_has_elements(std::span<const std::byte> bytes, const NpyArray& array, size_t count) {
  return (bytes.size() - array.data_start) / array.element_bytes >= count;
}

double npy_element(std::span<const std::byte> bytes, const NpyArray& array, size_t index) {
  const std::byte* p = bytes.data() + array.data_start + index * array.element_bytes;
  if (array.element_bytes == 4) {
    float x;
    std::memcpy(&x, p, 4);
    return x;
  }
  double x;
  std::memcpy(&x, p, 8);
  return x;
}

}  // namespace keyrig::io::npy_detail
