#include <unistd.h>

#include <cstdio>

#include <cstdlib>

#include "cli.hpp"
#include "keyrig/pipeline/bvh_units.hpp"

namespace keyrig::cli {

int report(const Error& e, bool writing) {
  std::fprintf(stderr, "keyrig: %s\n", e.to_string().c_str());
  switch (e.code) {
    case ErrorCode::InvalidArgument: return kExitUsage;
    case ErrorCode::Unsupported: return kExitUnsupported;
    case ErrorCode::Io: return writing ? kExitOutput : kExitNoInput;
    case ErrorCode::Parse:
    case ErrorCode::Format:
    case ErrorCode::Limit:
    case ErrorCode::NotFound: return kExitInput;
  }
  return kExitInput;
}

Progress::Progress(std::string label) : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) == 1) {}

Progress::~Progress() {
  if (printed_) std::fprintf(stderr, "\n");
}

void Progress::operator()(int done, int total) {
  if (!tty_ || total < 100) return;  // short clips finish before anyone looks
  printed_ = true;
  std::fprintf(stderr, "\r%s: %3d%% (%d/%d frames)", label_.c_str(),
               static_cast<int>(100.0 * done / std::max(1, total)), done, total);
  std::fflush(stderr);
}

// Metres per unit from --units; `fallback` when the option was not given.
Result<double> parse_units(const std::string& units, double fallback) {
  if (units.empty()) return fallback;
  if (units == "m") return 1.0;
  if (units == "cm") return 0.01;
  if (units == "mm") return 0.001;
  char* end = nullptr;
  const double v = std::strtod(units.c_str(), &end);
  if (end == units.c_str() || *end != '\0' || !(v > 0.0))
    return make_error(ErrorCode::InvalidArgument, "expected m, cm, mm or a positive number, got '" + units + "'",
                      "--units");
  return v;
}

Result<io::BvhClip> read_bvh_in_units(const std::string& path, const std::string& units) {
  io::BvhReadOptions bo;
  if (!units.empty()) {
    auto mpu = parse_units(units, 0.01);
    if (!mpu) return mpu.error();
    bo.metres_per_unit = *mpu;
    return io::read_bvh(path, bo);
  }
  // No --units: measure the skeleton in file units and say what was chosen.
  bo.metres_per_unit = 1.0;
  auto raw = io::read_bvh(path, bo);
  if (!raw) return raw.error();
  const pipeline::BvhUnitsGuess g = pipeline::guess_bvh_units(raw->skeleton);
  std::fprintf(stderr, "keyrig: %s: BVH units not given (--units): %s\n", path.c_str(), g.reason.c_str());
  bo.metres_per_unit = g.metres_per_unit;
  return io::read_bvh(path, bo);
}

}  // namespace keyrig::cli
