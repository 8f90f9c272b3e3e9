// Errors are values: every fallible call returns a Status or a Result<T> that
// carries a one-line reason a user can act on.
#pragma once

#include <cassert>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace ultron {

enum class ErrorCode {
  kOk = 0,
  kInvalidArgument,  // caller passed something unusable
  kIoError,          // the operating system refused (open, read, write)
  kTruncated,        // input ended before a structure was complete
  kCorrupt,          // input is complete but inconsistent (bad checksum, index out of range)
  kUnsupported,      // well-formed but uses something this build does not implement
  kLimitExceeded,    // a count or size is over a configured sanity limit
  kTrailingBytes,    // a structure was followed by bytes that belong to nothing
  kCancelled,        // stopped on request (signal, closed peer)
};

const char* error_code_name(ErrorCode code);

// `text` for a terminal or a log: control bytes (C0, DEL, C1) and bytes that
// are not UTF-8 as \xNN, the rest as it is. For messages that quote input.
std::string printable(std::string_view text);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok_status() { return Status(); }

  bool ok() const { return code_ == ErrorCode::kOk; }
  ErrorCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // Prefixes the message with where it happened ("frame_00003.ply: ...").
  Status with_context(const std::string& where) const;

 private:
  ErrorCode code_ = ErrorCode::kOk;
  std::string message_;
};

inline Status ok_status() { return Status(); }
Status invalid_argument(std::string message);
Status io_error(std::string message);  // appends strerror(errno) when errno is set
Status truncated(std::string message);
Status corrupt(std::string message);
Status unsupported(std::string message);
Status limit_exceeded(std::string message);
Status trailing_bytes(std::string message);

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  // A Result built from an ok Status has neither a value nor an error: it is
  // made an error here (and asserts in debug builds), so that ok() and
  // status().ok() never both say "fine" without a value to read (QA).
  Result(Status status) : data_(an_error(std::move(status))) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return std::holds_alternative<T>(data_); }
  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(data_);
  }
  // Only when ok(): on an error std::get throws std::bad_variant_access.
  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  static Status an_error(Status status) {
    assert(!status.ok() && "a Result built from a Status must carry an error");
    return status.ok() ? invalid_argument("a Result was built from an ok Status, without a value") : status;
  }
  std::variant<T, Status> data_;
};

}  // namespace ultron

#define ULTRON_CONCAT_INNER(a, b) a##b
#define ULTRON_CONCAT(a, b) ULTRON_CONCAT_INNER(a, b)

// Returns the Status from the enclosing function when `expr` failed.
#define ULTRON_RETURN_IF_ERROR(expr)                 \
  do {                                               \
    ::ultron::Status ultron_status_ = (expr);        \
    if (!ultron_status_.ok()) return ultron_status_; \
  } while (0)

// `ULTRON_ASSIGN_OR_RETURN(auto x, f());` binds the value or returns the error.
#define ULTRON_ASSIGN_OR_RETURN(lhs, expr) \
  ULTRON_ASSIGN_OR_RETURN_IMPL(ULTRON_CONCAT(ultron_result_, __LINE__), lhs, expr)
#define ULTRON_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                 \
  if (!tmp.ok()) return tmp.status();                \
  lhs = std::move(tmp).value()
