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

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "slds/base/status.h"

// The clip-input flags of the programs that read gait clips (slds_learn, slds_evaluate,
// slds_classify), defined in the program's own file (so --helpon=PROGRAM lists them) with
// one text; the program resolves them with
//   slds::ResolveClipSpecs(FLAGS_inputs, FLAGS_asf, FLAGS_data_dir, &specs, FLAGS_skeleton_map)
// and defines its own --inputs (whose text says what the clips are for).
#define SLDS_DEFINE_CLIP_INPUT_FLAGS()                                                              \
  DEFINE_string(asf, "", "ASF skeleton of every clip (empty: SUBJECT.asf next to each clip).");    \
  DEFINE_string(data_dir, "",                                                                       \
                "Instead of --inputs: every .amc and .bvh in this folder (or comma list of folders)."); \
  DEFINE_string(skeleton_map, "", "JSON skeleton map for a skeleton no built-in map fits "        \
                                  "(mocap/skeleton_map.h; CMU ASF, CMU BVH and Bandai are built in).")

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

// Comma-separated lists; fail naming the flag if the list or an item is empty or an
// item is not a number. (Callers for which an empty flag means "none" check first.)
std::vector<std::string> ParseStringListOrExit(const std::string& flag,
                                               const std::string& text);
std::vector<int> ParseIntListOrExit(const std::string& flag, const std::string& text);
std::vector<double> ParseDoubleListOrExit(const std::string& flag, const std::string& text);

// Writes the JSON object (pretty-printed) atomically to path if path is not empty: to
// its staged path when path is a declared output (Outputs below), with staged paths in
// strings replaced by final ones. An object summary gains "slds_version" (the library's
// version, unless the program set it). Keys whose value is NaN or Inf are left out (a
// quantity that does not exist); a non-finite number inside a list exits with code 2.
void WriteSummaryOrExit(const std::string& path, const nlohmann::json& summary);

// The program name (argv[0] without directories), for messages.
const std::string& ProgramName();

// The outputs of a run, written transactionally (slds/base/file_util.h): each goes to
// a staging path, and CommitOrExit() moves all of them into place at the successful end.
// Any earlier exit (a bad input found late, exit code 2, a crash, an exception) leaves
// every pre-existing file as it was and no new file behind. Output paths are checked up
// front: writable folder, not an input (every existing file named by a string flag that
// is not an output; for an .amc, every .asf beside it; for a folder, its .amc and .asf),
// not another output.
//
//   slds::Outputs outputs;
//   outputs.Declare("csv_out", FLAGS_csv_out);          // empty paths are ignored
//   outputs.Declare("summary_json", FLAGS_summary_json);
//   outputs.OpenOrExit();                               // checks; exit 2 naming the flag
//   ... WriteSequenceCsv(table, outputs.Path("csv_out"));
//   WriteSummaryOrExit(FLAGS_summary_json, summary);    // staged automatically
//   outputs.CommitOrExit();
class Outputs {
 public:
  Outputs();
  Outputs(const Outputs&) = delete;
  Outputs& operator=(const Outputs&) = delete;
  ~Outputs();  // without CommitOrExit(): nothing is changed

  void Declare(const std::string& flag, const std::string& path);
  void DeclareFolder(const std::string& flag, const std::string& path);
  // The output of --flag (declared before or after) draws PNG figures: OpenOrExit refuses
  // it when gnuplot is not on PATH. Outputs whose path ends in .png need no call.
  void DeclareFigures(const std::string& flag);
  // An input not named by a flag (e.g. a clip resolved from a folder).
  void DeclareInput(const std::string& path);

  // Checks every declared output and creates the staging folders; exit 2 naming the
  // flag on failure. Path() calls it if needed.
  void OpenOrExit();

  // Where to write the output of --flag: its staged path, "" if the flag was empty.
  std::string Path(const std::string& flag);
  // The staged path of a declared output given by its final path ("" if none).
  std::string StagedPathOf(const std::string& final_path);
  // text with staged paths replaced by final ones.
  std::string FinalPath(const std::string& text) const;

  // The usual report program: declares --output_dir (a folder) and --summary_json, opens
  // them, creates the staged folder and returns its path.
  std::string OpenReportFolderOrExit(const std::string& output_dir,
                                     const std::string& summary_json);

  // Moves every output into place (exit 2 on failure, nothing moved).
  void CommitOrExit();
  // Removes everything staged (called on every exit before the commit).
  void Abort();

 private:
  struct Entry {
    std::string flag;
    std::string path;
    bool folder = false;
    std::string staged;
  };
  std::vector<Entry> entries_;
  std::vector<std::string> extra_inputs_;
  std::vector<std::string> figure_flags_;
  std::unique_ptr<OutputTransaction> transaction_;
  bool opened_ = false;
};

// Same as outputs->CommitOrExit().
void CommitOutputsOrExit(Outputs* outputs);

// The usual end of a run: writes the summary (WriteSummaryOrExit), commits the outputs,
// prints report and a newline on stdout and returns 0 (main's exit code).
int FinishRunOrExit(const std::string& summary_json, const nlohmann::json& summary, Outputs* outputs,
                    const std::string& report);

// Exits with code 2 naming the flag behind an Options::IsValid message: the option the
// message starts with (its first word), renamed by renames (option -> flag) where the
// flag has another name.
[[noreturn]] void ExitWithOptionError(const std::string& error,
                                      const std::map<std::string, std::string>& renames = {});

// Checks a "name=value" flag assignment against the flag's type (int32, int64, uint64,
// double, bool) and exits with code 2 and one line naming the flag if it does not parse.
void CheckFlagValueOrExit(const std::string& assignment);

// Size flags are bounded so that a run cannot allocate without limit: exits with code
// 2 naming the flag unless minimum <= value <= maximum (docs/robustness.md lists the
// bounds).
void CheckFlagRangeOrExit(const std::string& flag, long long value, long long minimum,
                          long long maximum);

// The documented maximum (and loosest minimum) of each size flag; ParseFlagsOrExit
// checks every integer flag of the program that appears here.
struct FlagBound {
  const char* flag;
  long long minimum;
  long long maximum;
};
const std::vector<FlagBound>& SizeFlagBounds();
// The range of each real-valued flag: minimum (exclusive if exclusive_minimum) to
// maximum (inclusive); NaN is refused everywhere.
struct NumberFlagBound {
  const char* flag;
  double minimum;
  bool exclusive_minimum;
  double maximum;
};
const std::vector<NumberFlagBound>& NumberFlagBounds();
void CheckFlagBoundsOrExit();

// Estimated memory of a run (bytes) against the limit (SLDS_MEMORY_LIMIT_MB, default
// 4096): exits with code 2 naming the flag when above.
void CheckMemoryOrExit(const std::string& flag, double bytes);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_PROGRAM_H_
