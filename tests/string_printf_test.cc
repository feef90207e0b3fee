// base/string_printf.h: the same text as snprintf, of any length.
#include "slds/base/string_printf.h"

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

namespace slds {
namespace {

TEST(StringPrintfTest, MatchesSnprintfForShortText) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.3f deg, %d plants, %.9g", 2.34567, 12, 1.0 / 3.0);
  EXPECT_EQ(StringPrintf("%.3f deg, %d plants, %.9g", 2.34567, 12, 1.0 / 3.0), buffer);
  EXPECT_EQ(StringPrintf("%.*f", 2, -0.125), "-0.12");  // round half to even, as printf
  EXPECT_EQ(StringPrintf("%s", ""), "");
}

TEST(StringPrintfTest, LongTextIsNotTruncated) {
  const std::string word(1000, 'x');
  const std::string text = StringPrintf("[%s] %d", word.c_str(), 7);
  EXPECT_EQ(text.size(), 1000u + 4u);
  EXPECT_EQ(text, "[" + word + "] 7");
}

}  // namespace
}  // namespace slds
