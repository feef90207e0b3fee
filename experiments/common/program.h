// Shared plumbing of the experiment programs: flag parsing with exit code 2 on a bad
// flag, one-line errors, list parsing, and the summary JSON every program writes.
//
// Contract (DESIGN.md section 3): bad input -> one line naming the file, line or flag
// and what was expected, exit code 2, no half-written output.
//
//   int main(int argc, char** argv) {
//     slds::ParseFlagsOrExit("Simulates the walker.", &argc, &argv);
//     if (FLAGS_steps < 1) slds::ExitWithFlagError("steps", "expected an integer >= 1");
//     nlohmann::json summary = {{"frames", 100}};
//     slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
//   }
#ifndef SLDS_EXPERIMENTS_COMMON_PROGRAM_H_
#define SLDS_EXPERIMENTS_COMMON_PROGRAM_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/models/status.h"

namespace slds {

// Parses gflags from the command line. Unknown flags, malformed values and positional
// arguments print one line and exit with code 2 (plain gflags would exit with 1).
// --help behaves as usual. Also initializes glog (logging to stderr).
void ParseFlagsOrExit(const std::string& usage, int* argc, char*** argv);

// Prints "PROGRAM: --flag: message" and exits with code 2.
[[noreturn]] void ExitWithFlagError(const std::string& flag, const std::string& message);

// Prints "PROGRAM: message" and exits with code 2 (bad input data).
[[noreturn]] void ExitWithInputError(const std::string& message);

// Exits with code 2 and the status message if the status is an error.
void ExitIfError(const Status& status);

// Comma-separated lists; fail naming the flag if an item is empty or not a number.
std::vector<std::string> ParseStringListOrExit(const std::string& flag,
                                               const std::string& text);
std::vector<int> ParseIntListOrExit(const std::string& flag, const std::string& text);
std::vector<double> ParseDoubleListOrExit(const std::string& flag, const std::string& text);

// Writes the JSON object (pretty-printed) atomically to path if path is not empty.
void WriteSummaryOrExit(const std::string& path, const nlohmann::json& summary);

// The program name (argv[0] without directories), for messages.
const std::string& ProgramName();

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_PROGRAM_H_
