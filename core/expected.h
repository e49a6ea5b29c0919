#pragma once
// A value or an error with a message that says what was wrong and with which
// value. The core never throws across its boundary: a robot's control loop
// and the server's session must both survive any bad input.

#include <string>
#include <utility>
#include <variant>

namespace vlp {

// Broad classes of failure. Server, SDK and CLI map these to their own codes;
// the message carries the specifics (file, line, field, value).
enum class ErrorCode {
  kInvalidArgument,  // a value outside its documented range
  kParseError,       // bytes or text that do not follow their format
  kOutOfOrder,       // timestamps that go backwards
  kNotFound,         // a named thing (file, building, LED) that does not exist
  kLimitExceeded,    // a size or count over a named maximum
  kNoSolution,       // well-formed input from which no answer follows
  kIoError,          // the operating system refused a read or write
  kInternal,         // a bug: an invariant of ours did not hold
  kStorageFull,      // the disk (or a database's size limit) has no room left
};

const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;
};

inline Error make_error(ErrorCode code, std::string message) {
  return Error{code, std::move(message)};
}

// Minimal std::expected stand-in (C++20 has none). Access to the wrong
// alternative is a programming error and is checked by std::get.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : data_(std::in_place_index<0>, std::move(value)) {}  // NOLINT
  Expected(Error error) : data_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<0>(data_); }
  const T& value() const& { return std::get<0>(data_); }
  T&& value() && { return std::get<0>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const { return std::get<1>(data_); }

 private:
  std::variant<T, Error> data_;
};

// For operations that return nothing on success.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT
  static Status Ok() { return Status(); }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const { return error_; }

 private:
  Error error_;
  bool ok_ = true;
};

}  // namespace vlp
