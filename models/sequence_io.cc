#include "slds/models/sequence_io.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include <glog/logging.h>

#include "slds/base/file_util.h"

namespace slds {
namespace {

// Splits on commas and/or white space; empty fields between two commas are kept as
// empty tokens so that "1,,2" is reported rather than silently read as two numbers.
std::vector<std::string> SplitFields(const std::string& line, bool comma_separated,
                                     char separator = ',') {
  std::vector<std::string> fields;
  if (comma_separated) {
    std::string field;
    std::istringstream stream(line);
    while (std::getline(stream, field, separator)) {
      const size_t first = field.find_first_not_of(" \t");
      const size_t last = field.find_last_not_of(" \t");
      fields.push_back(first == std::string::npos ? std::string()
                                                  : field.substr(first, last - first + 1));
    }
    if (!line.empty() && line.back() == separator) fields.emplace_back();
  } else {
    std::istringstream stream(line);
    std::string field;
    while (stream >> field) fields.push_back(field);
  }
  return fields;
}

// A line of fields split at separator (',' or '\t') with RFC 4180 quoting: a field that starts (after blanks) with
// '"' runs to the matching '"', "" inside it being one quote. quoted[i] tells which
// fields were quoted. False on an unterminated quote or text after a closing quote.
bool SplitQuotedFields(const std::string& line, char separator, std::vector<std::string>* fields,
                       std::vector<bool>* quoted) {
  // Blanks around a field: spaces, and tabs unless they separate.
  auto blank = [separator](char c) { return c == ' ' || (c == '\t' && separator != '\t'); };
  fields->clear();
  quoted->clear();
  size_t i = 0;
  while (true) {
    while (i < line.size() && blank(line[i])) ++i;
    std::string field;
    bool is_quoted = false;
    if (i < line.size() && line[i] == '"') {
      is_quoted = true;
      ++i;
      while (true) {
        if (i >= line.size()) return false;
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += line[i++];
      }
      while (i < line.size() && blank(line[i])) ++i;
      if (i < line.size() && line[i] != separator) return false;
    } else {
      const size_t comma = line.find(separator, i);
      field = line.substr(i, comma == std::string::npos ? std::string::npos : comma - i);
      const size_t last = field.find_last_not_of(separator == '\t' ? " " : " \t");
      field = last == std::string::npos ? std::string() : field.substr(0, last + 1);
      i = comma == std::string::npos ? line.size() : comma;
    }
    fields->push_back(field);
    quoted->push_back(is_quoted);
    if (i >= line.size()) break;
    ++i;  // the separator
    if (i == line.size()) {  // a trailing comma: one more, empty field
      fields->emplace_back();
      quoted->push_back(false);
      break;
    }
  }
  return true;
}

// Values beyond this make the squared sums of projections, PCA and identification
// overflow downstream (1e12 squared over 1e7 samples stays far below 1.8e308);
// docs/robustness.md.
constexpr double kMaxCsvMagnitude = 1e12;

bool ParseFiniteDouble(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) {
    // Fortran writes exponents with D (1.5D-03; the DaISy files do).
    const size_t d = text.find_first_of("dD");
    if (d == std::string::npos || d == 0 || end != text.c_str() + d) return false;
    std::string fixed = text;
    fixed[d] = 'e';
    *value = std::strtod(fixed.c_str(), &end);
    if (end != fixed.c_str() + fixed.size()) return false;
  }
  return std::isfinite(*value) && std::abs(*value) <= kMaxCsvMagnitude;
}

void StripLineEnd(std::string* line) {
  while (!line->empty() && (line->back() == '\r' || line->back() == '\n')) line->pop_back();
}

std::string Where(const std::string& path, int line_number) {
  return path + " line " + std::to_string(line_number);
}

}  // namespace

Status ReadSequenceCsv(const std::string& path, Sequence* sequence) {
  CHECK(sequence != nullptr);
  std::string contents;
  SLDS_RETURN_IF_ERROR(ReadTextFileToString(path, &contents));
  std::istringstream stream(contents);
  std::string line;
  int line_number = 0;
  std::vector<std::string> names;
  // Comma-separated, or tab-separated if the header row has tabs and no comma.
  char separator = ',';
  std::vector<bool> quoted;
  while (names.empty() && std::getline(stream, line)) {
    ++line_number;
    StripLineEnd(&line);
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line.find(',') == std::string::npos && line.find('\t') != std::string::npos) {
      separator = '\t';
    }
    if (!SplitQuotedFields(line, separator, &names, &quoted)) {
      return Status::Error(Where(path, line_number) + ": unterminated or misplaced '\"' in the header");
    }
  }
  if (names.empty()) return Status::Error(path + ": empty file, expected a header row");
  // R's write.csv: a first column "" holds row names.
  const bool row_names = names.size() > 1 && names[0].empty() && quoted[0];
  if (row_names) names.erase(names.begin());
  for (const std::string& name : names) {
    double unused;
    if (name.empty()) return Status::Error(Where(path, line_number) + ": empty column name");
    if (ParseFiniteDouble(name, &unused)) {
      return Status::Error(Where(path, line_number) +
                           ": expected a header row of channel names, found the number '" +
                           name + "'");
    }
  }
  std::vector<double> values;
  int rows = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    StripLineEnd(&line);
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields;
    if (!SplitQuotedFields(line, separator, &fields, &quoted)) {
      return Status::Error(Where(path, line_number) + ": unterminated or misplaced '\"'");
    }
    if (row_names && !fields.empty()) fields.erase(fields.begin());
    if (fields.size() != names.size()) {
      return Status::Error(Where(path, line_number) + ": expected " +
                           std::to_string(names.size()) + " values, found " +
                           std::to_string(fields.size()));
    }
    for (size_t c = 0; c < fields.size(); ++c) {
      double value;
      if (!ParseFiniteDouble(fields[c], &value)) {
        return Status::Error(Where(path, line_number) + ": column '" + names[c] +
                             "': expected a finite number with |value| <= 1e12, found '" +
                             PrintableExcerpt(fields[c]) + "'");
      }
      values.push_back(value);
    }
    ++rows;
  }
  if (rows == 0) return Status::Error(path + ": no data rows after the header");
  Sequence result;
  result.channel_names = names;
  result.samples = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                                  Eigen::RowMajor>>(values.data(), rows,
                                                                    names.size())
                       .transpose();
  const Status valid = result.Validate();
  if (!valid.ok()) return valid.WithContext(path);
  *sequence = std::move(result);
  return Status::Ok();
}

Status WriteSequenceCsv(const Sequence& sequence, const std::string& path) {
  SLDS_RETURN_IF_ERROR(sequence.Validate());
  std::string text;
  for (int c = 0; c < sequence.num_channels(); ++c) {
    if (c > 0) text += ',';
    text += sequence.channel_names[c];
  }
  text += '\n';
  char buffer[40];
  for (int t = 0; t < sequence.num_frames(); ++t) {
    for (int c = 0; c < sequence.num_channels(); ++c) {
      if (c > 0) text += ',';
      std::snprintf(buffer, sizeof(buffer), "%.17g", sequence.samples(c, t));
      text += buffer;
    }
    text += '\n';
  }
  return WriteFileAtomically(path, text);
}

Status ReadNumericMatrix(const std::string& path, Eigen::MatrixXd* matrix) {
  CHECK(matrix != nullptr);
  std::string contents;
  SLDS_RETURN_IF_ERROR(ReadTextFileToString(path, &contents));
  std::istringstream stream(contents);
  std::string line;
  int line_number = 0;
  std::vector<double> values;
  long columns = -1;
  long rows = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    StripLineEnd(&line);
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#' || line[first] == '%') continue;
    const std::vector<std::string> fields =
        SplitFields(line, line.find(',') != std::string::npos);
    if (columns < 0) {
      // A header row (no field a number) names the columns; the data follow.
      bool header = !fields.empty();
      for (const std::string& field : fields) {
        // Not a number of any kind (nan and inf parse, and are refused below).
        char* end = nullptr;
        std::strtod(field.c_str(), &end);
        double unused;
        header = header && !field.empty() && end == field.c_str() &&
                 !ParseFiniteDouble(field, &unused) &&
                 (std::isalpha(static_cast<unsigned char>(field[0])) || field[0] == '_' ||
                  field[0] == '"');
      }
      if (header) continue;
      columns = static_cast<long>(fields.size());
    }
    if (static_cast<long>(fields.size()) != columns) {
      return Status::Error(Where(path, line_number) + ": expected " +
                           std::to_string(columns) + " numbers, found " +
                           std::to_string(fields.size()));
    }
    for (const std::string& field : fields) {
      double value;
      if (!ParseFiniteDouble(field, &value)) {
        return Status::Error(Where(path, line_number) +
                             ": expected a finite number with |value| <= 1e12, found '" +
                             PrintableExcerpt(field) + "'");
      }
      values.push_back(value);
    }
    ++rows;
  }
  if (rows == 0) return Status::Error(path + ": no numeric rows");
  *matrix = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                           Eigen::RowMajor>>(values.data(), rows, columns);
  return Status::Ok();
}

}  // namespace slds
