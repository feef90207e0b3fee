// Shared plumbing of the experiment programs: flag parsing with exit code 2 on a bad
// flag, one-line errors, list parsing, and the summary JSON every program writes.
//
// Contract (docs/design.md, "Programs"): bad input -> one line naming the file, line or
// flag and what was expected, exit code 2, no half-written output. Every program is a
// tool: --version prints "PROGRAM (slds) VERSION", --help and --helpon=PROGRAM name the
// program, and a program whose defaults alone would start a long job or write files
// prints its usage and exits 2 unless given its required flags (RequireFlagsOrExit).
//
//   int main(int argc, char** argv) {
//     slds::ParseFlagsOrExit("Simulates the walker.", &argc, &argv);
//     slds::RequireFlagsOrExit({"output_dir"});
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

// Call right after ParseFlagsOrExit. Run without any flag, the program prints its usage
// line, the flags in `required` and "see --help" to stderr and exits with code 2 (so a
// program whose defaults would start a long job or write files does nothing by
// accident). With flags but without one of `required` (set on the command line or in a
// --flagfile), it prints "PROGRAM: --flag: required (see --help)" and exits with code 2.
// Programs that check their own required flags pass {} and keep their messages.
void RequireFlagsOrExit(const std::vector<std::string>& required);

// "PROGRAM (slds) VERSION", what --version prints.
std::string VersionLine();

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
