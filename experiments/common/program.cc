#include "experiments/common/program.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "slds/models/file_util.h"
#include "slds/models/version.h"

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
  // bad flag becomes exit code 2 with gflags' own message.
  std::string text;
  for (int i = 1; i < *argc; ++i) {
    std::string arg = (*argv)[i];
    if (arg.size() < 2 || arg[0] != '-') {
      ExitWithFlagError(arg, "unexpected positional argument; every option is a --flag");
    }
    arg = arg.substr(arg[1] == '-' ? 2 : 1);
    const size_t equals = arg.find('=');
    std::string name = arg.substr(0, equals);
    if (equals == std::string::npos) {
      const bool negated_bool = name.rfind("no", 0) == 0 && IsBoolFlag(name.substr(2));
      if (!FlagExists(name) && !negated_bool) {
        ExitWithFlagError(name, "unknown flag (see --help)");
      }
      if (!IsBoolFlag(name) && !negated_bool) {
        if (i + 1 >= *argc) ExitWithFlagError(name, "missing value");
        arg = name + "=" + (*argv)[++i];
      }
    } else if (!FlagExists(name)) {
      ExitWithFlagError(name, "unknown flag (see --help)");
    }
    text += "--" + arg + "\n";
  }
  if (!gflags::ReadFlagsFromString(text, (*argv)[0], /*errors_are_fatal=*/false)) {
    std::cerr << ProgramName() << ": invalid flag value (see the message above)\n";
    std::exit(2);
  }
  *argc = 1;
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

void WriteSummaryOrExit(const std::string& path, const nlohmann::json& summary) {
  if (path.empty()) return;
  ExitIfError(WriteFileAtomically(path, summary.dump(2) + "\n"));
}

}  // namespace slds
