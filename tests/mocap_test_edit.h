// Text edits for the mocap reader tests: they break a valid file in one place.
#ifndef SLDS_TESTS_MOCAP_TEST_EDIT_H_
#define SLDS_TESTS_MOCAP_TEST_EDIT_H_

#include <string>

#include <gtest/gtest.h>

namespace slds {
namespace testing {

// text with the first occurrence of from replaced by to (from must occur).
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// text with every LF turned into CRLF.
inline std::string ToCrlf(const std::string& text) {
  std::string crlf;
  for (const char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  return crlf;
}

}  // namespace testing
}  // namespace slds

#endif  // SLDS_TESTS_MOCAP_TEST_EDIT_H_
