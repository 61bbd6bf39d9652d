#include <unistd.h>

#include <cstdio>

#include "cli.hpp"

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

}  // namespace keyrig::cli
