#include "slds/base/string_printf.h"

#include <cstdarg>
#include <cstdio>
#include <vector>

namespace slds {

std::string StringPrintf(const char* format, ...) {
  char small[256];
  va_list args;
  va_start(args, format);
  va_list retry;
  va_copy(retry, args);
  const int length = std::vsnprintf(small, sizeof(small), format, args);
  va_end(args);
  std::string result;
  if (length < 0) {
    result.clear();  // an encoding error: nothing formatted
  } else if (static_cast<size_t>(length) < sizeof(small)) {
    result.assign(small, static_cast<size_t>(length));
  } else {
    std::vector<char> large(static_cast<size_t>(length) + 1);
    std::vsnprintf(large.data(), large.size(), format, retry);
    result.assign(large.data(), static_cast<size_t>(length));
  }
  va_end(retry);
  return result;
}

}  // namespace slds
