// Line and token helpers shared by the ASF, AMC and BVH readers (internal to mocap/).
//
// SplitTextLines cuts a file into lines (LF, CRLF or CR alone; a UTF-8 byte order mark at the start is skipped),
// numbering them from 1, and refuses binary content: any byte below 0x20 other than
// tab, CR and LF, or 0x7f, gives "PATH line N: unexpected byte 0x00 (expected ASCII
// text)". Tokens are whitespace separated.
//
//   std::vector<slds::TextLine> lines;
//   SLDS_RETURN_IF_ERROR(slds::SplitTextLines(contents, "07.asf", &lines));
//   std::vector<std::string> tokens = slds::SplitTokens(lines[0].text);
#ifndef SLDS_MOCAP_INTERNAL_TEXT_LINES_H_
#define SLDS_MOCAP_INTERNAL_TEXT_LINES_H_

#include <string>
#include <vector>

#include "slds/base/status.h"

namespace slds {

struct TextLine {
  int number = 0;    // 1-based line number in the file.
  std::string text;  // Without the line ending.
};

Status SplitTextLines(const std::string& contents, const std::string& path,
                      std::vector<TextLine>* lines);

std::vector<std::string> SplitTokens(const std::string& text);

// True when the whole token is a finite decimal number (no "nan", "inf", "1.5x").
bool ParseFiniteDouble(const std::string& token, double* value);
// Like ParseFiniteDouble but also accepts "inf", "-inf", "+inf" (ASF limits).
bool ParseDoubleOrInfinity(const std::string& token, double* value);
// True when the whole token is a decimal integer that fits in an int.
bool ParseInt(const std::string& token, int* value);

// "PATH line N: " prefix for messages.
std::string AtLine(const std::string& path, int line);

// Lower-cases ASCII letters.
std::string ToLower(std::string text);

// Shortens a token for an error message (at most 40 characters, non-printable bytes
// shown as '?').
std::string QuoteToken(const std::string& token);

}  // namespace slds

#endif  // SLDS_MOCAP_INTERNAL_TEXT_LINES_H_
