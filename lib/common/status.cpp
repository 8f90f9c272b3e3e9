#include "ultron/status.h"

#include <cerrno>
#include <cstring>

namespace ultron {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kInvalidArgument: return "invalid argument";
    case ErrorCode::kIoError: return "i/o error";
    case ErrorCode::kTruncated: return "truncated";
    case ErrorCode::kCorrupt: return "corrupt";
    case ErrorCode::kUnsupported: return "unsupported";
    case ErrorCode::kLimitExceeded: return "limit exceeded";
    case ErrorCode::kTrailingBytes: return "trailing bytes";
    case ErrorCode::kCancelled: return "cancelled";
  }
  return "unknown";
}

Status Status::with_context(const std::string& where) const {
  if (ok() || where.empty()) return *this;
  return Status(code_, where + ": " + message_);
}

Status invalid_argument(std::string message) { return Status(ErrorCode::kInvalidArgument, std::move(message)); }
Status io_error(std::string message) {
  if (errno != 0) message += std::string(" (") + std::strerror(errno) + ")";
  return Status(ErrorCode::kIoError, std::move(message));
}
Status truncated(std::string message) { return Status(ErrorCode::kTruncated, std::move(message)); }
Status corrupt(std::string message) { return Status(ErrorCode::kCorrupt, std::move(message)); }
Status unsupported(std::string message) { return Status(ErrorCode::kUnsupported, std::move(message)); }
Status limit_exceeded(std::string message) { return Status(ErrorCode::kLimitExceeded, std::move(message)); }
Status trailing_bytes(std::string message) { return Status(ErrorCode::kTrailingBytes, std::move(message)); }

}  // namespace ultron
