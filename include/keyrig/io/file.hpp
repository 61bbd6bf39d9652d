// keyrig/io/file.hpp — reading whole files and writing them atomically.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "keyrig/core/result.hpp"
#include "keyrig/io/limits.hpp"

namespace keyrig::io {

// Reads the whole file. Errors: Io (missing, unreadable), Limit (larger than max_bytes).
Result<std::vector<std::byte>> read_file(const std::string& path,
                                         std::size_t max_bytes = Limits{}.max_file_bytes);

// Writes `bytes` to a temporary file next to `path`, flushes it, then renames it over `path`,
// so `path` is either untouched or complete. Errors: Io, naming `path`.
Status write_file_atomic(const std::string& path, std::span<const std::byte> bytes);
Status write_file_atomic(const std::string& path, const std::string& text);

// True when `a` and `b` name the same file: the same existing file by any path (links,
// `./x` and `x`), or the same path once made absolute and normalised when either is missing.
// Empty paths name no file.
bool same_file(const std::string& a, const std::string& b);

// The file name without directories and without the last extension ("a/b/walk.json" → "walk").
std::string file_stem(const std::string& path);
// Lower-case last extension including the dot (".glb"), or "".
std::string file_extension(const std::string& path);

}  // namespace keyrig::io
