// Status: the result of a library call that can fail on bad data.
//
// Library functions never abort on user data (docs/design.md, "Failures"). They return
// a Status; on failure its message is one line naming what was wrong and what was
// expected, e.g. "dryer.dat line 12: expected 2 numbers, found 3".
//
//   slds::Status status = slds::ReadSequenceCsv("walk.csv", &sequence);
//   if (!status.ok()) {
//     std::cerr << status.message() << "\n";
//     return 2;
//   }
#ifndef SLDS_BASE_STATUS_H_
#define SLDS_BASE_STATUS_H_

#include <ostream>
#include <string>
#include <utility>

namespace slds {

// [[nodiscard]]: a Status that nobody looks at is a failure nobody hears of, so the
// compiler warns when a call's Status is dropped.
class [[nodiscard]] Status {
 public:
  Status() = default;  // OK.
  [[nodiscard]] static Status Ok() { return Status(); }
  [[nodiscard]] static Status Error(std::string message) {
    return Status(std::move(message));
  }

  bool ok() const { return !failed_; }
  const std::string& message() const { return message_; }

  // Prefixes the message with context ("file.amc: " + message) and returns it.
  [[nodiscard]] Status WithContext(const std::string& context) const {
    return ok() ? *this : Error(context + ": " + message_);
  }

 private:
  explicit Status(std::string message) : failed_(true), message_(std::move(message)) {}
  bool failed_ = false;
  std::string message_;
};

inline std::ostream& operator<<(std::ostream& os, const Status& status) {
  return os << (status.ok() ? std::string("OK") : status.message());
}

// Returns from the enclosing function if the expression is a failed Status.
#define SLDS_RETURN_IF_ERROR(expr)             \
  do {                                         \
    ::slds::Status slds_status_ = (expr);      \
    if (!slds_status_.ok()) return slds_status_; \
  } while (0)

}  // namespace slds

#endif  // SLDS_BASE_STATUS_H_
