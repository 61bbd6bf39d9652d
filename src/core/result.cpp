#include "keyrig/core/result.hpp"

namespace keyrig {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return "invalid argument";
    case ErrorCode::Parse: return "parse error";
    case ErrorCode::Format: return "format error";
    case ErrorCode::Unsupported: return "unsupported";
    case ErrorCode::Limit: return "limit exceeded";
    case ErrorCode::NotFound: return "not found";
    case ErrorCode::Io: return "i/o error";
  }
  return "error";
}

std::string Error::to_string() const {
  if (where.empty()) return message;
  return where + ": " + message;
}

}  // namespace keyrig
