#include "keyrig/io/file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

namespace keyrig::io {

Result<std::vector<std::byte>> read_file(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return make_error(ErrorCode::Io, "cannot open file (missing or not a regular file)", path);
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return make_error(ErrorCode::Io, "cannot read file size: " + ec.message(), path);
  if (size > max_bytes)
    return make_error(ErrorCode::Limit,
                      "file is " + std::to_string(size) + " bytes, limit is " + std::to_string(max_bytes),
                      path);
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::Io, std::string("cannot open file: ") + std::strerror(errno), path);
  std::vector<std::byte> data(static_cast<size_t>(size));
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
  if (!in && size > 0) return make_error(ErrorCode::Io, "short read", path);
  return data;
}

Status write_file_atomic(const std::string& path, std::span<const std::byte> bytes) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp" + std::to_string(rd()));
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f)
      return make_error(ErrorCode::Io, std::string("cannot create output: ") + std::strerror(errno), path);
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                    std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return make_error(ErrorCode::Io, "cannot write output (disk full?)", path);
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    const std::string why = ec.message();  // before remove() reuses ec
    fs::remove(tmp, ec);
    return make_error(ErrorCode::Io, "cannot move output into place: " + why, path);
  }
  return Ok{};
}

bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  if (a.empty() || b.empty()) return false;
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  const fs::path pa = fs::weakly_canonical(fs::absolute(a, ec), ec);
  if (ec) return false;  // not known to be the same (two failed lookups would both be empty)
  const fs::path pb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return !ec && pa == pb;
}

Status write_file_atomic(const std::string& path, const std::string& text) {
  return write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

std::string file_stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

std::string file_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace keyrig::io
