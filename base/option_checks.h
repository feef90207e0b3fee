// One-line checks in an Options struct's IsValid(std::string* error).
//
// Every algorithm's Options has `bool IsValid(std::string* error) const`, which returns
// false with a one-line message naming the field and what was expected. InvalidOption
// writes that message and returns false, so that a check is one line:
//
//   auto is_valid = [](double step, int iterations, std::string* error) {
//     if (!(step > 0.0)) return slds::InvalidOption(error, "step must be > 0");
//     if (iterations < 1) return slds::InvalidOption(error, "iterations must be >= 1");
//     return true;
//   };
//   std::string error;
//   bool valid = is_valid(0.5, 0, &error);  // false; error "iterations must be >= 1"
//
// Checks stay ordinary if statements (not a chain of calls) so that a later check may
// rely on an earlier one, e.g. index a vector whose size was checked above.
#ifndef SLDS_BASE_OPTION_CHECKS_H_
#define SLDS_BASE_OPTION_CHECKS_H_

#include <string>
#include <utility>

namespace slds {

inline bool InvalidOption(std::string* error, std::string message) {
  *error = std::move(message);
  return false;
}

}  // namespace slds

#endif  // SLDS_BASE_OPTION_CHECKS_H_
