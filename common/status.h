#pragma once

#include <optional>
#include <string>
#include <utility>

#include <cassert>
#include <cstdlib>
#include <iostream>

namespace rl {

// Outcome of an operation that touches the environment (file, SQL, HTTP, parse).
// The message names the file, line, field or request that was wrong.
class Status {
 public:
  enum class Code {
    kOk = 0,
    kInvalidArgument,  // Bad input: malformed file, NaN, out-of-range value.
    kNotFound,         // Unknown id, missing file.
    kAlreadyExists,
    kFailedPrecondition,
    kOutOfRange,
    kUnavailable,      // A server that does not answer, a busy database.
    kDataLoss,         // Truncated or corrupt data.
    kPermissionDenied,
    kResourceExhausted,  // Oversized request, rate limit.
    kInternal,
  };

  Status() = default;
  Status(Code code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string ToString() const;

  // Returns a copy with `context` prepended to the message ("context: message").
  Status WithContext(const std::string& context) const;

 private:
  Code code_ = Code::kOk;
  std::string message_;
};

const char* StatusCodeName(Status::Code code);

inline Status InvalidArgumentError(std::string m) {
  return Status(Status::Code::kInvalidArgument, std::move(m));
}
inline Status NotFoundError(std::string m) { return Status(Status::Code::kNotFound, std::move(m)); }
inline Status AlreadyExistsError(std::string m) {
  return Status(Status::Code::kAlreadyExists, std::move(m));
}
inline Status FailedPreconditionError(std::string m) {
  return Status(Status::Code::kFailedPrecondition, std::move(m));
}
inline Status OutOfRangeError(std::string m) {
  return Status(Status::Code::kOutOfRange, std::move(m));
}
inline Status UnavailableError(std::string m) {
  return Status(Status::Code::kUnavailable, std::move(m));
}
inline Status DataLossError(std::string m) { return Status(Status::Code::kDataLoss, std::move(m)); }
inline Status PermissionDeniedError(std::string m) {
  return Status(Status::Code::kPermissionDenied, std::move(m));
}
inline Status ResourceExhaustedError(std::string m) {
  return Status(Status::Code::kResourceExhausted, std::move(m));
}
inline Status InternalError(std::string m) { return Status(Status::Code::kInternal, std::move(m)); }

// A value or the Status that explains why there is none.
template <typename T>
class StatusOr {
 public:
  StatusOr(const T& value) : value_(value) {}             // NOLINT: implicit by design.
  StatusOr(T&& value) : value_(std::move(value)) {}       // NOLINT
  StatusOr(const Status& status) : status_(status) {      // NOLINT
    RL_CHECK_STATUS_NOT_OK(status_);
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  const T& value() const& { CheckOk(); return *value_; }
  T& value() & { CheckOk(); return *value_; }
  T&& value() && { CheckOk(); return std::move(*value_); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  static void RL_CHECK_STATUS_NOT_OK(const Status& s) {
    if (s.ok()) {
      std::cerr << "StatusOr constructed from an OK status without a value\n";
      std::abort();
    }
  }
  void CheckOk() const {
    if (!status_.ok()) {
      std::cerr << "StatusOr::value() on error: " << status_.ToString() << "\n";
      std::abort();
    }
  }

  Status status_;
  std::optional<T> value_;
};

}  // namespace rl

// Returns early from a function returning Status/StatusOr when `expr` fails.
#define RL_RETURN_IF_ERROR(expr)             \
  do {                                       \
    const ::rl::Status rl_status_ = (expr);  \
    if (!rl_status_.ok()) return rl_status_; \
  } while (0)

#define RL_CONCAT_INNER(a, b) a##b
#define RL_CONCAT(a, b) RL_CONCAT_INNER(a, b)
#define RL_ASSIGN_OR_RETURN(lhs, expr) \
  RL_ASSIGN_OR_RETURN_IMPL(RL_CONCAT(rl_statusor_, __LINE__), lhs, expr)
#define RL_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                             \
  if (!tmp.ok()) return tmp.status();            \
  lhs = std::move(tmp).value()

// Aborts with a message when an invariant is broken (a bug, not bad input).
#define RL_CHECK(cond)                                                                  \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::cerr << __FILE__ << ":" << __LINE__ << ": check failed: " #cond << std::endl; \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)
