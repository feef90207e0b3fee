// Reading and writing numeric tables: CSV sequences with a header row, and plain
// numeric matrices (whitespace- or comma-separated, '#' or '%' comments) such as the
// DaISy system-identification files.
//
// CSV layout: the first line names the channels ("lfemur.rx,rfemur.rx"), then one row
// per frame. Read as a Sequence, the file's columns become the m channels and its rows
// the T frames (samples is m x T). Errors name the file and the 1-based line.
//
//   slds::Sequence walk;
//   slds::Status status = slds::ReadSequenceCsv("walker.csv", &walk);
//   Eigen::MatrixXd table;  // rows x columns, as in the file.
//   status = slds::ReadNumericMatrix("dryer.dat", &table);   // e.g. the DaISy dryer data set
//   status = slds::WriteSequenceCsv(walk, "copy.csv");
#ifndef SLDS_MODELS_SEQUENCE_IO_H_
#define SLDS_MODELS_SEQUENCE_IO_H_

#include <string>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/sequence.h"

namespace slds {

// Reads a CSV file with a header row of channel names. Every row must have as many
// finite numbers as the header has names. Fields may be quoted ("lfemur.rx", "1.5"; a
// doubled quote inside is one quote), as R's write.csv and spreadsheets write them; a
// first column whose quoted header is empty ("") is R's row names and is skipped.
// sample_rate_hz is left at its default unless the caller sets it afterwards.
Status ReadSequenceCsv(const std::string& path, Sequence* sequence);

// Writes the header and one row per frame, numbers with 17 significant digits (exact
// round trip), atomically.
Status WriteSequenceCsv(const Sequence& sequence, const std::string& path);

// Reads a numeric matrix: one row per non-empty, non-comment line, numbers separated
// by white space and/or commas. All rows must have the same count; NaN/Inf rejected.
Status ReadNumericMatrix(const std::string& path, Eigen::MatrixXd* matrix);

}  // namespace slds

#endif  // SLDS_MODELS_SEQUENCE_IO_H_
