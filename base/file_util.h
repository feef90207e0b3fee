// File helpers shared by every layer: whole-file reads, atomic writes and output
// transactions.
//
// Outputs are written to "PATH.tmp.<pid>" and renamed over PATH only when complete, so a
// failed or interrupted program never leaves a half-written output file. A program with
// several outputs goes one step further with an OutputTransaction: every output is
// written into a staging folder inside its target folder and renamed into place only
// when the whole run has succeeded, so a failing run changes no pre-existing file and
// leaves no new one.
//
//   slds::Status status = slds::WriteFileAtomically("model.json", text);
//   std::string contents;
//   status = slds::ReadFileToString("model.json", &contents);
//
//   slds::OutputTransaction outputs;
//   outputs.AddInput("walk.amc");
//   std::string csv;                                   // where to write walk.csv
//   status = outputs.AddFile("out/walk.csv", &csv);    // checked: writable, not an input
//   status = slds::WriteFileAtomically(csv, text);     // ... every output of the run
//   status = outputs.Commit();                         // all renamed into place
#ifndef SLDS_BASE_FILE_UTIL_H_
#define SLDS_BASE_FILE_UTIL_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "slds/base/status.h"

namespace slds {

// The largest input file a reader accepts (256 MB; a 14-minute AMC at 120 Hz is about
// 60 MB). Larger files are refused before anything is read.
constexpr std::int64_t kMaxInputFileBytes = std::int64_t{256} << 20;

// Reads the whole file. Only regular files are read: a folder, a FIFO, a device
// (/dev/zero, /dev/urandom) or a socket fails with one line naming the path, without
// blocking and without reading; so does a file above max_bytes (checked before
// reading). Fails with "PATH: cannot open ..." if it cannot be read.
Status ReadFileToString(const std::string& path, std::string* contents);
Status ReadFileToString(const std::string& path, std::int64_t max_bytes,
                        std::string* contents);

// A text file as ReadFileToString reads it, made plain for line readers: a UTF-8 byte
// order mark at the start is dropped and every line end (CR LF, or CR alone) becomes LF,
// so line numbers count the same for every convention.
Status ReadTextFileToString(const std::string& path, std::string* contents);
void NormalizeText(std::string* text);


// Writes contents to path atomically (temporary file, then rename). Creates no
// directories: the parent must exist.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Creates the directory and its parents if missing (like mkdir -p).
Status MakeDirectories(const std::string& path);

// text made safe for a one-line message: bytes outside printable ASCII as \xNN, at
// most max_length characters of the text (then "...").
std::string PrintableExcerpt(const std::string& text, size_t max_length = 40);

// The file name without directories and without the last extension:
// "data/cmu/35_01.amc" -> "35_01".
std::string FileStem(const std::string& path);

// The outputs of one run, committed all together or not at all.
//
// Each target folder F gets one staging folder F/.slds-staging.<pid>; a file output
// F/NAME is written as F/.slds-staging.<pid>/NAME (same name, so extensions and stems
// and side files such as NAME.gp stay as the writer expects), a folder output D is
// written into its own staging folder (or, if D does not exist yet, into the staging
// folder of its nearest existing ancestor). Commit() first checks every file about to
// be moved (none may replace an input or a folder, every target folder is writable,
// no replaced file is immutable, no folder the run creates has appeared meanwhile),
// then renames each into place: within one file system, so each move is atomic and
// cannot run out of space. A replaced file is kept (hard link) until every move has
// succeeded; if one fails, what moved is put back, so the commit is all or nothing. A
// new folder is created by one rename that fails if the folder exists by then: of two
// runs creating the same folder, one wins whole and the other fails. Abort() (and the
// destructor, if Commit() was not reached) removes the staging folders. Staging
// folders left by a killed process (SIGKILL) are swept by the next run in that folder.
class OutputTransaction {
 public:
  OutputTransaction() = default;
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;
  ~OutputTransaction();

  // A file the run reads: no output may be it (hard links and symbolic links
  // included). Paths that do not exist are ignored.
  void AddInput(const std::string& path);

  // A folder the run reads: no output folder may be it or lie inside it (a report
  // folder inside a data folder). Paths that are not folders are ignored.
  void AddInputFolder(const std::string& path);

  // Registers the output file at path and sets *staged to where the program writes
  // it. Fails with "PATH: ..." if path is empty, is a folder, is an input or another
  // output, or if its folder does not exist or cannot be written.
  Status AddFile(const std::string& path, std::string* staged);

  // Registers the output folder at path (created at commit if missing) and sets
  // *staged to the folder the program writes into. Fails if path is an existing file,
  // an input or another output, or if nothing on its path can be written.
  Status AddFolder(const std::string& path, std::string* staged);

  // Moves everything staged into place. After a failure nothing has been moved (the
  // checks come first) and the staging folders are removed.
  Status Commit();

  // Removes every staging folder; nothing pre-existing is changed.
  void Abort();

  // text with every staged path replaced by its final path (for messages and
  // summaries that name an output).
  std::string FinalPath(const std::string& text) const;

  bool committed() const { return committed_; }

 private:
  Status StagingFolder(const std::string& target, std::string* staging);
  Status CheckNotInputOrOutput(const std::string& path, const std::string& canonical) const;

  std::vector<std::string> inputs_;              // canonical paths of input files
  std::vector<std::string> input_folders_;       // canonical paths of input folders
  std::vector<std::string> outputs_;             // canonical paths of declared outputs
  std::map<std::string, std::string> staging_;   // canonical target folder -> staging
  std::vector<std::pair<std::string, std::string>> renames_;  // staged -> final, for FinalPath
  std::vector<std::string> new_folders_;         // canonical folders the commit creates
  bool committed_ = false;
};

}  // namespace slds

#endif  // SLDS_BASE_FILE_UTIL_H_
