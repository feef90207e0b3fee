// printf-style formatting into a std::string.
//
// StringPrintf(format, ...) returns what std::snprintf would write for the same format
// and arguments, of any length (no fixed buffer to size, no truncation). The format is
// checked against the arguments by the compiler (GCC/Clang format attribute). Numbers in
// reports and summaries use it ("%.3f", "%.9g"), one call in place of a buffer,
// snprintf and a copy.
//
//   std::string rms = slds::StringPrintf("%.3f deg", 2.34567);       // "2.346 deg"
//   std::string line = slds::StringPrintf("%d plants over %d frames", 12, 600);
#ifndef SLDS_BASE_STRING_PRINTF_H_
#define SLDS_BASE_STRING_PRINTF_H_

#include <string>

namespace slds {

#if defined(__GNUC__) || defined(__clang__)
std::string StringPrintf(const char* format, ...) __attribute__((format(printf, 1, 2)));
#else
std::string StringPrintf(const char* format, ...);
#endif

}  // namespace slds

#endif  // SLDS_BASE_STRING_PRINTF_H_
