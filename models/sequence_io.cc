#include "slds/models/sequence_io.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include <glog/logging.h>

#include "slds/models/file_util.h"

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
  while (names.empty() && std::getline(stream, line)) {
    ++line_number;
    StripLineEnd(&line);
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line.find(',') == std::string::npos && line.find('\t') != std::string::npos) {
      separator = '\t';
    }
    names = SplitFields(line, true, separator);
  }
  if (names.empty()) return Status::Error(path + ": empty file, expected a header row");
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
    const std::vector<std::string> fields = SplitFields(line, true, separator);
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
