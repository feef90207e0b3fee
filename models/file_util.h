// File helpers shared by every layer: whole-file reads and atomic writes.
//
// Outputs are written to "PATH.tmp.<pid>" and renamed over PATH only when complete, so a
// failed or interrupted program never leaves a half-written output file.
//
//   slds::Status status = slds::WriteFileAtomically("model.json", text);
//   std::string contents;
//   status = slds::ReadFileToString("model.json", &contents);
#ifndef SLDS_MODELS_FILE_UTIL_H_
#define SLDS_MODELS_FILE_UTIL_H_

#include <string>

#include "slds/models/status.h"

namespace slds {

// Reads the whole file. Fails with "PATH: cannot open" if it cannot be read.
Status ReadFileToString(const std::string& path, std::string* contents);

// Writes contents to path atomically (temporary file, then rename). Creates no
// directories: the parent must exist.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Creates the directory and its parents if missing (like mkdir -p).
Status MakeDirectories(const std::string& path);

// The file name without directories and without the last extension:
// "data/cmu/35_01.amc" -> "35_01".
std::string FileStem(const std::string& path);

}  // namespace slds

#endif  // SLDS_MODELS_FILE_UTIL_H_
