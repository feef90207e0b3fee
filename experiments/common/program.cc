#include "experiments/common/program.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "slds/base/file_util.h"
#include "slds/base/gnuplot.h"
#include "slds/base/version.h"

namespace slds {
namespace {

std::string& MutableProgramName() {
  static std::string name = "program";
  return name;
}

// Number of command-line arguments after the program name, before parsing.
int& MutableArgumentCount() {
  static int count = 0;
  return count;
}

// gflags' help flags; they go through gflags' own parser, which prints and exits.
bool IsHelpFlag(const std::string& arg) {
  std::string name = arg.substr(0, arg.find('='));
  name.erase(0, name.find_first_not_of('-'));
  return name == "help" || name == "helpfull" || name == "helpshort" || name == "helpon" ||
         name == "helpmatch" || name == "helppackage" || name == "helpxml";
}

bool IsBoolFlag(const std::string& name) {
  gflags::CommandLineFlagInfo info;
  if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) return false;
  return info.type == "bool";
}

bool FlagExists(const std::string& name) {
  gflags::CommandLineFlagInfo info;
  return gflags::GetCommandLineFlagInfo(name.c_str(), &info);
}

// --flagfile: at most this many files per run (includes are followed).
constexpr int kMaxFlagfiles = 100;
// A flagfile is at most 1 MB (a flag per line; the largest shipped one is 1 kB).
constexpr std::int64_t kMaxFlagfileBytes = std::int64_t{1} << 20;

// The flag lines of a flagfile: blank lines and lines starting with # are skipped, every
// other line must be one --flag or --flag=value (gflags' lines naming programs are not
// supported). Leading and trailing spaces and a CR are dropped.
Status ReadFlagfileLines(const std::string& path, std::vector<std::string>* lines) {
  std::string contents;
  SLDS_RETURN_IF_ERROR(ReadFileToString(path, kMaxFlagfileBytes, &contents));
  std::stringstream stream(contents);
  std::string line;
  for (int number = 1; std::getline(stream, line); ++number) {
    const size_t begin = line.find_first_not_of(" \t\r");
    if (begin == std::string::npos || line[begin] == '#') continue;
    line = line.substr(begin, line.find_last_not_of(" \t\r") + 1 - begin);
    if (line.size() < 2 || line[0] != '-') {
      return Status::Error(path + " line " + std::to_string(number) +
                           ": expected --flag=value, found '" + PrintableExcerpt(line) + "'");
    }
    lines->push_back(line);
  }
  return Status::Ok();
}

}  // namespace

const std::string& ProgramName() { return MutableProgramName(); }

std::string VersionLine() { return ProgramName() + " (slds) " + kVersion; }

void ParseFlagsOrExit(const std::string& usage, int* argc, char*** argv) {
  const std::string path = (*argv)[0];
  MutableProgramName() = path.substr(path.find_last_of('/') + 1);
  MutableArgumentCount() = *argc - 1;
  // gflags names the program in its help from argv (without it: "UNKNOWN").
  gflags::SetArgv(*argc, const_cast<const char**>(*argv));
  gflags::SetUsageMessage(usage);
  gflags::SetVersionString(std::string("(slds) ") + kVersion);
  FLAGS_logtostderr = true;
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = (*argv)[i];
    if (arg == "--version" || arg == "-version") {
      std::cout << VersionLine() << "\n";
      std::exit(0);
    }
    if (IsHelpFlag(arg)) {
      gflags::ParseCommandLineFlags(argc, argv, true);
      std::exit(0);
    }
  }
  // Everything else is collected into flagfile text and read non-fatally, so that a
  // bad flag becomes exit code 2 with gflags' own message. --flagfile is expanded here
  // (gflags' own reader would block on a FIFO, read /dev/zero without end and exit 1 on
  // a missing file): its lines take its place among the arguments.
  std::vector<std::string> args((*argv) + 1, (*argv) + *argc);
  int flagfiles = 0;
  std::string text;
  for (size_t i = 0; i < args.size(); ++i) {
    std::string arg = args[i];
    if (arg.size() < 2 || arg[0] != '-') {
      ExitWithFlagError(arg, "unexpected positional argument; every option is a --flag");
    }
    arg = arg.substr(arg[1] == '-' ? 2 : 1);
    const size_t equals = arg.find('=');
    std::string name = arg.substr(0, equals);
    if (name == "flagfile") {
      if (equals == std::string::npos && i + 1 >= args.size()) {
        ExitWithFlagError(name, "missing value");
      }
      const std::string path = equals == std::string::npos ? args[++i] : arg.substr(equals + 1);
      if (++flagfiles > kMaxFlagfiles) {
        ExitWithFlagError(name, "more than " + std::to_string(kMaxFlagfiles) +
                                    " flagfiles (one includes itself?)");
      }
      std::vector<std::string> lines;
      const Status read = ReadFlagfileLines(path, &lines);
      if (!read.ok()) ExitWithFlagError(name, read.message());
      args.insert(args.begin() + static_cast<std::ptrdiff_t>(i) + 1, lines.begin(), lines.end());
      continue;
    }
    if (equals == std::string::npos) {
      const bool negated_bool = name.rfind("no", 0) == 0 && IsBoolFlag(name.substr(2));
      if (!FlagExists(name) && !negated_bool) {
        ExitWithFlagError(name, "unknown flag (see --help)");
      }
      if (!IsBoolFlag(name) && !negated_bool) {
        if (i + 1 >= args.size()) ExitWithFlagError(name, "missing value");
        arg = name + "=" + args[++i];
      }
    } else if (!FlagExists(name)) {
      ExitWithFlagError(name, "unknown flag (see --help)");
    }
    // A line break would start a new line of the flag text below (a second flag).
    if (arg.find_first_of("\n\r") != std::string::npos) {
      ExitWithFlagError(name, "a value may not hold a line break");
    }
    CheckFlagValueOrExit(arg);
    text += "--" + arg + "\n";
  }
  if (!gflags::ReadFlagsFromString(text, (*argv)[0], /*errors_are_fatal=*/false)) {
    std::cerr << ProgramName() << ": invalid flag value (see the message above)\n";
    std::exit(2);
  }
  *argc = 1;
  CheckFlagBoundsOrExit();
  google::InitGoogleLogging((*argv)[0]);
}

void RequireFlagsOrExit(const std::vector<std::string>& required) {
  std::vector<std::string> missing;
  for (const std::string& name : required) {
    gflags::CommandLineFlagInfo info;
    CHECK(gflags::GetCommandLineFlagInfo(name.c_str(), &info)) << "no flag --" << name;
    if (info.is_default) missing.push_back(name);
  }
  if (MutableArgumentCount() == 0) {
    // Nothing given: the usage, what is required, where the flags are listed.
    std::cerr << ProgramName() << ": " << gflags::ProgramUsage() << "\n";
    if (!missing.empty()) {
      std::cerr << ProgramName() << ": required:";
      for (const std::string& name : missing) std::cerr << " --" << name;
      std::cerr << "\n";
    }
    std::cerr << ProgramName() << ": no flags given; see --help for every flag\n";
    std::exit(2);
  }
  if (!missing.empty()) ExitWithFlagError(missing.front(), "required (see --help)");
}

void ExitWithFlagError(const std::string& flag, const std::string& message) {
  std::cerr << ProgramName() << ": --" << flag << ": " << message << "\n";
  std::exit(2);
}

void ExitWithInputError(const std::string& message) {
  std::cerr << ProgramName() << ": " << message << "\n";
  std::exit(2);
}

void ExitIfError(const Status& status) {
  if (!status.ok()) ExitWithInputError(status.message());
}

std::vector<std::string> ParseStringListOrExit(const std::string& flag,
                                               const std::string& text) {
  if (text.empty()) ExitWithFlagError(flag, "expected a non-empty comma-separated list");
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    if (item.empty()) ExitWithFlagError(flag, "empty item in the list '" + text + "'");
    items.push_back(item);
  }
  if (!text.empty() && text.back() == ',') {
    ExitWithFlagError(flag, "empty item in the list '" + text + "'");
  }
  return items;
}

std::vector<double> ParseDoubleListOrExit(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  for (const std::string& item : ParseStringListOrExit(flag, text)) {
    char* end = nullptr;
    const double value = std::strtod(item.c_str(), &end);
    if (end != item.c_str() + item.size() || !std::isfinite(value)) {
      ExitWithFlagError(flag, "expected a comma-separated list of numbers, found '" + item +
                                  "'");
    }
    values.push_back(value);
  }
  return values;
}

std::vector<int> ParseIntListOrExit(const std::string& flag, const std::string& text) {
  std::vector<int> values;
  for (const std::string& item : ParseStringListOrExit(flag, text)) {
    char* end = nullptr;
    const long value = std::strtol(item.c_str(), &end, 10);
    if (end != item.c_str() + item.size() || value < -1000000000L || value > 1000000000L) {
      ExitWithFlagError(flag, "expected a comma-separated list of integers, found '" + item +
                                  "'");
    }
    values.push_back(static_cast<int>(value));
  }
  return values;
}

std::string StagedSummaryText(const std::string& path, const nlohmann::json& summary,
                              std::string* staged_path);

void WriteSummaryOrExit(const std::string& path, const nlohmann::json& summary) {
  if (path.empty()) return;
  std::string staged = path;
  const std::string text = StagedSummaryText(path, summary, &staged);
  ExitIfError(WriteFileAtomically(staged, text));
}

// ---------------------------------------------------------------------------------
// Transactional outputs, flag types and bounds.

namespace {

Outputs*& ActiveOutputs() {
  static Outputs* active = nullptr;
  return active;
}

// Held while outputs are opened, committed or removed, so that the cleanup after a
// signal never runs in the middle of a commit (it waits for it, then finds it done).
std::recursive_mutex& OutputsMutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

// Every staging folder is removed however the process ends before the commit.
void AbortAndDie() {
  std::lock_guard<std::recursive_mutex> lock(OutputsMutex());
  if (ActiveOutputs() != nullptr) {
    Outputs* outputs = ActiveOutputs();
    ActiveOutputs() = nullptr;
    outputs->Abort();
  }
}

// Signals: the handler only records. It writes the signal number into a pipe (write(2)
// is async-signal-safe; no malloc, no lock) and, for a fault (SIGSEGV, SIGBUS, SIGFPE,
// SIGABRT), waits there since returning would repeat the fault. A cleanup thread,
// blocked on the pipe from the start, removes the staging folders in normal context
// and then ends the process with the signal's default action. alarm(2) bounds the
// cleanup: if it cannot finish (a lock held by the interrupted thread), SIGALRM ends
// the process after 10 s and the next run in that folder sweeps the leftover.
int g_signal_pipe[2] = {-1, -1};
volatile std::sig_atomic_t g_signal_seen = 0;

void OnFatalSignal(int signal_number) {
  const bool fault = signal_number == SIGSEGV || signal_number == SIGBUS ||
                     signal_number == SIGFPE || signal_number == SIGABRT ||
                     signal_number == SIGILL;
  if (g_signal_seen == 0) {
    g_signal_seen = signal_number;
    const unsigned char byte = static_cast<unsigned char>(signal_number);
    const int saved_errno = errno;
    if (::write(g_signal_pipe[1], &byte, 1) != 1) {
      // No cleanup thread to tell: end now (leftovers are swept by the next run).
      ::signal(signal_number, SIG_DFL);
      ::raise(signal_number);
    }
    ::alarm(10);
    errno = saved_errno;
  }
  if (fault) {
    for (;;) ::pause();
  }
}

void CleanupAfterSignal() {
  // This thread takes none of the signals itself (they go to the program's threads).
  sigset_t all;
  sigfillset(&all);
  pthread_sigmask(SIG_BLOCK, &all, nullptr);
  unsigned char byte = 0;
  for (;;) {
    const ssize_t got = ::read(g_signal_pipe[0], &byte, 1);
    if (got == 1) break;
    if (got < 0 && errno == EINTR) continue;
    return;  // the pipe closed: no signal will come
  }
  const int signal_number = byte;
  AbortAndDie();
  ::signal(signal_number, SIG_DFL);
  sigset_t just;
  sigemptyset(&just);
  sigaddset(&just, signal_number);
  pthread_sigmask(SIG_UNBLOCK, &just, nullptr);
  ::raise(signal_number);
  std::_Exit(128 + signal_number);
}

void InstallCleanupHandlers() {
  static bool installed = false;
  if (installed) return;
  installed = true;
  std::atexit([] { AbortAndDie(); });
  std::set_terminate([] {
    AbortAndDie();
    std::cerr << ProgramName() << ": internal error (uncaught exception)\n";
    std::_Exit(3);
  });
  google::InstallFailureFunction([] {
    AbortAndDie();
    std::abort();
  });
  if (::pipe2(g_signal_pipe, O_CLOEXEC) != 0) return;
  std::thread(CleanupAfterSignal).detach();
  struct sigaction action;
  std::memset(&action, 0, sizeof(action));
  action.sa_handler = OnFatalSignal;
  sigfillset(&action.sa_mask);  // no second handler inside the first
  action.sa_flags = SA_RESTART;
  for (int signal_number :
       {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGSEGV, SIGABRT, SIGFPE, SIGBUS, SIGILL}) {
    ::sigaction(signal_number, &action, nullptr);
  }
}

// The files a run may read, from the values of its string flags.
void CollectFlagInputs(const std::vector<std::string>& output_flags,
                       OutputTransaction* transaction) {
  namespace fs = std::filesystem;
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const gflags::CommandLineFlagInfo& info : flags) {
    if (info.type != "string" || info.current_value.empty()) continue;
    if (std::find(output_flags.begin(), output_flags.end(), info.name) != output_flags.end()) {
      continue;
    }
    std::stringstream stream(info.current_value);
    std::string item;
    while (std::getline(stream, item, ',')) {
      std::error_code error;
      if (item.empty() || !fs::exists(item, error)) continue;
      const bool folder = fs::is_directory(item, error);
      const fs::path beside = folder ? fs::path(item) : fs::path(item).parent_path();
      if (!folder) transaction->AddInput(item);
      if (folder) transaction->AddInputFolder(item);
      // Clips find their skeleton beside them; folders are read for clips.
      if (folder || fs::path(item).extension() == ".amc") {
        for (const fs::directory_entry& entry :
             fs::directory_iterator(beside.empty() ? fs::path(".") : beside, error)) {
          const std::string extension = entry.path().extension().string();
          if (extension == ".asf" || (folder && extension == ".amc")) {
            transaction->AddInput(entry.path().string());
          }
        }
      }
    }
  }
}

}  // namespace

Outputs::Outputs() : transaction_(new OutputTransaction) {
  InstallCleanupHandlers();
  std::lock_guard<std::recursive_mutex> lock(OutputsMutex());
  ActiveOutputs() = this;
}

Outputs::~Outputs() {
  std::lock_guard<std::recursive_mutex> lock(OutputsMutex());
  if (transaction_ != nullptr && !transaction_->committed()) transaction_->Abort();
  if (ActiveOutputs() == this) ActiveOutputs() = nullptr;
}

void Outputs::Declare(const std::string& flag, const std::string& path) {
  CHECK(!opened_) << "Declare before OpenOrExit";
  entries_.push_back({flag, path, false, ""});
}

void Outputs::DeclareFolder(const std::string& flag, const std::string& path) {
  CHECK(!opened_) << "DeclareFolder before OpenOrExit";
  entries_.push_back({flag, path, true, ""});
}

void Outputs::DeclareFigures(const std::string& flag) {
  CHECK(!opened_) << "DeclareFigures before OpenOrExit";
  figure_flags_.push_back(flag);
}

void Outputs::DeclareInput(const std::string& path) {
  if (opened_) {
    transaction_->AddInput(path);
  } else {
    extra_inputs_.push_back(path);
  }
}

void Outputs::OpenOrExit() {
  std::lock_guard<std::recursive_mutex> lock(OutputsMutex());
  if (opened_) return;
  opened_ = true;
  std::vector<std::string> output_flags;
  for (const Entry& entry : entries_) output_flags.push_back(entry.flag);
  CollectFlagInputs(output_flags, transaction_.get());
  for (const std::string& input : extra_inputs_) transaction_->AddInput(input);
  // Folders first, so that a file inside a new output folder is staged with it.
  std::stable_sort(entries_.begin(), entries_.end(),
                   [](const Entry& a, const Entry& b) { return a.folder > b.folder; });
  // A PNG that cannot be drawn is refused before any work (not after it, at the figure).
  for (const Entry& entry : entries_) {
    const bool png = !entry.folder && entry.path.size() >= 4 &&
                     entry.path.compare(entry.path.size() - 4, 4, ".png") == 0;
    const bool figures = std::find(figure_flags_.begin(), figure_flags_.end(), entry.flag) !=
                         figure_flags_.end();
    if (entry.path.empty() || !(png || figures)) continue;
    const Status gnuplot = CheckGnuplotAvailable();
    if (!gnuplot.ok()) {
      ExitWithFlagError(entry.flag, std::string(png ? "cannot draw this PNG: "
                                                    : "cannot draw its figures: ") +
                                        gnuplot.message());
    }
  }
  for (Entry& entry : entries_) {
    if (entry.path.empty()) continue;
    const Status status = entry.folder ? transaction_->AddFolder(entry.path, &entry.staged)
                                       : transaction_->AddFile(entry.path, &entry.staged);
    if (!status.ok()) ExitWithFlagError(entry.flag, status.message());
  }
}

std::string Outputs::OpenReportFolderOrExit(const std::string& output_dir,
                                            const std::string& summary_json) {
  DeclareFolder("output_dir", output_dir);
  Declare("summary_json", summary_json);
  OpenOrExit();
  const std::string staged = Path("output_dir");
  ExitIfError(MakeDirectories(staged));
  return staged;
}

std::string Outputs::Path(const std::string& flag) {
  OpenOrExit();
  for (const Entry& entry : entries_) {
    if (entry.flag == flag) return entry.staged;
  }
  LOG(FATAL) << "output --" << flag << " was not declared";
  return "";
}

std::string Outputs::StagedPathOf(const std::string& final_path) {
  OpenOrExit();
  for (const Entry& entry : entries_) {
    if (!entry.path.empty() && entry.path == final_path) return entry.staged;
  }
  return "";
}

std::string Outputs::FinalPath(const std::string& text) const {
  return transaction_->FinalPath(text);
}

void Outputs::CommitOrExit() {
  OpenOrExit();
  Status status;
  {
    std::lock_guard<std::recursive_mutex> lock(OutputsMutex());
    status = transaction_->Commit();
  }
  if (!status.ok()) ExitWithInputError(status.message());
}

void Outputs::Abort() {
  if (!transaction_->committed()) transaction_->Abort();
}

void CommitOutputsOrExit(Outputs* outputs) { outputs->CommitOrExit(); }

int FinishRunOrExit(const std::string& summary_json, const nlohmann::json& summary, Outputs* outputs,
                    const std::string& report) {
  WriteSummaryOrExit(summary_json, summary);
  outputs->CommitOrExit();
  std::cout << report << "\n";
  return 0;
}

void ExitWithOptionError(const std::string& error, const std::map<std::string, std::string>& renames) {
  const std::string option = error.substr(0, error.find(' '));
  const auto it = renames.find(option);
  ExitWithFlagError(it == renames.end() ? option : it->second, error);
}

namespace {

// Staged paths inside the JSON strings become the final ones.
void ReplaceStagedPaths(const Outputs& outputs, nlohmann::json* json) {
  if (json->is_string()) {
    *json = outputs.FinalPath(json->get<std::string>());
  } else if (json->is_array() || json->is_object()) {
    for (nlohmann::json& item : *json) ReplaceStagedPaths(outputs, &item);
  }
}

bool IsNonFinite(const nlohmann::json& json) {
  return json.is_number_float() && !std::isfinite(json.get<double>());
}

// A quantity that does not exist is left out: object keys whose value is NaN or Inf are
// removed. Returns whether a non-finite number remains inside an array (where leaving
// it out would shift the others), and where.
bool HasNonFinite(nlohmann::json* json, std::string* where) {
  if (IsNonFinite(*json)) return true;
  if (json->is_object()) {
    for (auto it = json->begin(); it != json->end();) {
      if (IsNonFinite(it.value())) {
        it = json->erase(it);
        continue;
      }
      if (HasNonFinite(&it.value(), where)) {
        *where = it.key() + (where->empty() ? "" : "." + *where);
        return true;
      }
      ++it;
    }
  } else if (json->is_array()) {
    for (size_t i = 0; i < json->size(); ++i) {
      if (HasNonFinite(&(*json)[i], where)) {
        *where = "[" + std::to_string(i) + "]" + (where->empty() ? "" : "." + *where);
        return true;
      }
    }
  }
  return false;
}

}  // namespace

std::string StagedSummaryText(const std::string& path, const nlohmann::json& summary,
                              std::string* staged_path) {
  nlohmann::json copy = summary;
  if (copy.is_object() && !copy.contains("slds_version")) copy["slds_version"] = kVersion;
  std::string where;
  if (HasNonFinite(&copy, &where)) {
    ExitWithInputError(path + ": the summary holds a non-finite number at " + where +
                       " (the input is out of the range the program can handle)");
  }
  Outputs* outputs = ActiveOutputs();
  if (outputs == nullptr) return copy.dump(2) + "\n";
  const std::string staged = outputs->StagedPathOf(path);
  if (!staged.empty()) *staged_path = staged;
  ReplaceStagedPaths(*outputs, &copy);
  return copy.dump(2) + "\n";
}

void CheckFlagValueOrExit(const std::string& assignment) {
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos) return;
  const std::string name = assignment.substr(0, equals);
  const std::string value = assignment.substr(equals + 1);
  gflags::CommandLineFlagInfo info;
  if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) return;
  const char* begin = value.c_str();
  char* end = nullptr;
  errno = 0;
  bool ok = !value.empty();
  if (info.type == "int32" || info.type == "int64") {
    const long long parsed = std::strtoll(begin, &end, 10);
    ok = ok && end == begin + value.size() && errno == 0 &&
         (info.type == "int64" || (parsed >= std::numeric_limits<int32_t>::min() &&
                                   parsed <= std::numeric_limits<int32_t>::max()));
  } else if (info.type == "uint64" || info.type == "uint32") {
    ok = ok && value[0] != '-';
    const unsigned long long parsed = std::strtoull(begin, &end, 10);
    ok = ok && end == begin + value.size() && errno == 0 &&
         (info.type == "uint64" || parsed <= std::numeric_limits<uint32_t>::max());
  } else if (info.type == "double") {
    std::strtod(begin, &end);
    ok = ok && end == begin + value.size() && errno != ERANGE;
  } else if (info.type == "bool") {
    static const std::vector<std::string> kBools = {"true", "false", "1", "0", "yes",
                                                   "no",   "t",     "f", "y", "n"};
    std::string lower = value;
    std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
    ok = std::find(kBools.begin(), kBools.end(), lower) != kBools.end();
  } else {
    return;
  }
  if (!ok) {
    const std::string shown = value.size() > 40 ? value.substr(0, 40) + "..." : value;
    ExitWithFlagError(name, "expected " +
                                std::string(info.type == "double" ? "a number"
                                            : info.type == "bool" ? "true or false"
                                                                  : "an integer (" + info.type + ")") +
                                ", got '" + shown + "'");
  }
}

void CheckFlagRangeOrExit(const std::string& flag, long long value, long long minimum,
                          long long maximum) {
  if (value < minimum || value > maximum) {
    ExitWithFlagError(flag, "expected an integer in [" + std::to_string(minimum) + ", " +
                                std::to_string(maximum) + "], got " + std::to_string(value));
  }
}

void CheckMemoryOrExit(const std::string& flag, double bytes) {
  double limit_mb = 4096.0;
  if (const char* text = std::getenv("SLDS_MEMORY_LIMIT_MB")) {
    char* end = nullptr;
    const double parsed = std::strtod(text, &end);
    if (end != text && parsed > 0.0 && std::isfinite(parsed)) limit_mb = parsed;
  }
  if (!(bytes <= limit_mb * 1024.0 * 1024.0)) {
    std::ostringstream message;
    message.precision(3);
    message << "the run would need about " << bytes / (1024.0 * 1024.0) << " MB, above the "
            << limit_mb << " MB limit (SLDS_MEMORY_LIMIT_MB); use a smaller value";
    ExitWithFlagError(flag, message.str());
  }
}

const std::vector<FlagBound>& SizeFlagBounds() {
  // One table for every program (docs/robustness.md): the largest value of each size
  // flag, so that no flag can make a run allocate or loop without limit. The lower
  // ends are the loosest any program accepts; programs check their own stricter ones.
  static const std::vector<FlagBound> kBounds = {
      {"steps", 1, 100000},              {"walker_steps", 1, 1000},
      // Synthesis: 1e5 frames took 13 s of CPU and 460 MB (all outputs), so the bound is
      // 5e4 (7 minutes at 120 Hz).
      {"frames", 2, 50000},              {"synthesis_frames", 2, 50000},
      {"block_rows", 0, 1000},           {"detection_block_rows", 1, 1000},
      {"linearized_block_rows", 1, 1000}, {"noise_block_rows", 1, 1000},
      {"rank", 0, 10000},                {"window", 1, 100001},
      {"state_dim", 1, 1000},            {"pca_components", 1, 1000},
      {"modes", 1, 16},                  {"max_iterations", 0, 100000},
      {"switching_max_iterations", 0, 100000}, {"pem_iterations", 1, 100000},
      {"switch_window", 0, 1000},        {"switch_latency", 0, 100000},
      {"near_radius", 0, 100000},        {"first_frame", 0, 10000000},
      {"num_shards", 1, 100000},         {"shard_index", 0, 99999},
      {"threads", 1, 64},                {"filmstrip_frames", 1, 100},
      {"filmstrip_step", 1, 100000},     {"draws", 1, 100000},
      {"noise_draws", 1, 100000},        {"switching_draws", 1, 100000},
      {"seeds", 1, 100000},              {"jitter_seeds", 1, 100000},
      {"noise_states", 1, 100},          {"noise_outputs", 1, 100},
      {"noise_frames", 1, 10000},      {"pem_max_segments", 1, 1000000},
      {"tolerance", 0, 1000000},         {"order", 0, 1000},
      {"max_order", 0, 1000},            {"segment_length", 0, 10000000},
      {"near_switch_window", 0, 100000}, {"var_order", 0, 1000},
      {"num_threads", 1, 64},            {"latency", 1, 100000},
      {"blend_frames", 0, 1000},         {"band_horizon", 1, 100000},
      {"bootstrap_replicates", 0, 10000}, {"timing_repeats", 1, 100},
      {"first_mode", 0, 15}};
  return kBounds;
}

const std::vector<NumberFlagBound>& NumberFlagBounds() {
  // The same for the real-valued flags: NaN is outside every range.
  static const std::vector<NumberFlagBound> kBounds = {
      // dt, slope, slope_jitter and snr_db: the walker programs check them themselves
      // (models/passive_walker.h WalkerOptions::IsValid).
      {"sample_rate_hz", 0.0, true, 1e5},       {"noise_slope", 0.001, false, 0.015},
      {"tie_weight", -1e12, false, 1e12},         {"max_cycle_radius", 0.0, true, 1.0},
      {"subspace_offset_cycles", 0.0, false, 100.0}, {"run_speed_mps", 0.0, true, 20.0},
      {"residual_window_seconds", 0.0, true, 1e4}, {"cadence_slack", 0.0, false, 10.0},
      {"chain_end_fraction", 0.0, false, 1.0},  {"noise_variance", 0.0, true, 1e6},
      {"gain_scale", 0.0, false, 100.0}};
  return kBounds;
}

void CheckFlagBoundsOrExit() {
  for (const FlagBound& bound : SizeFlagBounds()) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(bound.flag, &info)) continue;
    if (info.type != "int32" && info.type != "int64") continue;
    if (info.filename.find("experiments/") == std::string::npos) continue;
    CheckFlagRangeOrExit(bound.flag, std::strtoll(info.current_value.c_str(), nullptr, 10),
                         bound.minimum, bound.maximum);
  }
  for (const NumberFlagBound& bound : NumberFlagBounds()) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(bound.flag, &info) || info.type != "double") continue;
    if (info.filename.find("experiments/") == std::string::npos) continue;
    const double value = std::strtod(info.current_value.c_str(), nullptr);
    const bool above_minimum = bound.exclusive_minimum ? value > bound.minimum
                                                       : value >= bound.minimum;
    if (!(above_minimum && value <= bound.maximum)) {
      std::ostringstream range;
      range << (bound.exclusive_minimum ? "(" : "[") << bound.minimum << ", " << bound.maximum
            << "]";
      ExitWithFlagError(bound.flag, "expected a number in " + range.str() + ", got " +
                                        PrintableExcerpt(info.current_value));
    }
  }
  // The memory limit of CheckMemoryOrExit, if set, must be a number of MB.
  if (const char* text = std::getenv("SLDS_MEMORY_LIMIT_MB")) {
    char* end = nullptr;
    const double parsed = std::strtod(text, &end);
    if (end == text || *end != '\0' || !(parsed >= 1.0 && parsed <= 1e8)) {
      std::cerr << ProgramName() << ": environment variable SLDS_MEMORY_LIMIT_MB: expected a "
                << "number of MB in [1, 1e8], got '" << PrintableExcerpt(text) << "'\n";
      std::exit(2);
    }
  }
}

}  // namespace slds
