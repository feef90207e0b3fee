#include "slds/mocap/internal/text_lines.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace slds {

Status SplitTextLines(const std::string& contents, const std::string& path,
                      std::vector<TextLine>* lines) {
  lines->clear();
  int number = 1;
  // A UTF-8 byte order mark (some Windows editors write one) is not content.
  size_t begin = contents.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  for (size_t i = begin; i <= contents.size(); ++i) {
    const bool at_end = i == contents.size();
    const unsigned char c = at_end ? '\n' : static_cast<unsigned char>(contents[i]);
    // A CR not followed by LF ends a line too (classic Mac line ends).
    if (c == '\r' && (i + 1 >= contents.size() || contents[i + 1] != '\n')) {
      lines->push_back(TextLine{number, contents.substr(begin, i - begin)});
      ++number;
      begin = i + 1;
      continue;
    }
    if (c == '\n') {
      if (at_end && begin == contents.size()) break;  // File ends with a newline.
      size_t end = i;
      if (end > begin && contents[end - 1] == '\r') --end;
      lines->push_back(TextLine{number, contents.substr(begin, end - begin)});
      ++number;
      begin = i + 1;
      continue;
    }
    const bool control = (c < 0x20 && c != '\t' && c != '\r') || c == 0x7f;
    if (control) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%02x", c);
      lines->clear();
      return Status::Error(AtLine(path, number) + "unexpected byte " + hex +
                           " (expected ASCII text)");
    }
  }
  return Status::Ok();
}

std::vector<std::string> SplitTokens(const std::string& text) {
  std::vector<std::string> tokens;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) ++i;
    size_t j = i;
    while (j < text.size() && text[j] != ' ' && text[j] != '\t' && text[j] != '\r') ++j;
    if (j > i) tokens.push_back(text.substr(i, j - i));
    i = j;
  }
  return tokens;
}

namespace {

bool ParseDoubleImpl(const std::string& token, bool allow_infinity, double* value) {
  if (token.empty()) return false;
  const std::string lower = ToLower(token);
  if (lower == "inf" || lower == "+inf" || lower == "-inf") {
    if (!allow_infinity) return false;
    *value = lower[0] == '-' ? -HUGE_VAL : HUGE_VAL;
    return true;
  }
  // strtod also accepts "nan", "infinity" and hexadecimal; only plain decimals pass.
  for (const char c : token) {
    const bool ok = (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' ||
                    c == 'E';
    if (!ok) return false;
  }
  errno = 0;
  char* end = nullptr;
  const double parsed = std::strtod(token.c_str(), &end);
  if (end != token.c_str() + token.size()) return false;
  if (!std::isfinite(parsed)) return false;
  *value = parsed;
  return true;
}

}  // namespace

bool ParseFiniteDouble(const std::string& token, double* value) {
  return ParseDoubleImpl(token, /*allow_infinity=*/false, value);
}

bool ParseDoubleOrInfinity(const std::string& token, double* value) {
  return ParseDoubleImpl(token, /*allow_infinity=*/true, value);
}

bool ParseInt(const std::string& token, int* value) {
  if (token.empty() || token.size() > 11) return false;
  for (size_t i = 0; i < token.size(); ++i) {
    const char c = token[i];
    const bool sign = i == 0 && (c == '-' || c == '+') && token.size() > 1;
    if (!sign && (c < '0' || c > '9')) return false;
  }
  const long parsed = std::strtol(token.c_str(), nullptr, 10);
  if (parsed < INT_MIN || parsed > INT_MAX) return false;
  *value = static_cast<int>(parsed);
  return true;
}

std::string AtLine(const std::string& path, int line) {
  return path + " line " + std::to_string(line) + ": ";
}

std::string ToLower(std::string text) {
  for (char& c : text) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return text;
}

std::string QuoteToken(const std::string& token) {
  std::string shown;
  for (const char c : token) {
    const unsigned char u = static_cast<unsigned char>(c);
    shown += (u >= 0x20 && u < 0x7f) ? c : '?';
    if (shown.size() >= 40) {
      shown += "...";
      break;
    }
  }
  return "'" + shown + "'";
}

}  // namespace slds
