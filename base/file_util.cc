#include "slds/base/file_util.h"

#include <fcntl.h>
#include <linux/fs.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace slds {

Status ReadFileToString(const std::string& path, std::string* contents) {
  return ReadFileToString(path, kMaxInputFileBytes, contents);
}

Status ReadFileToString(const std::string& path, std::int64_t max_bytes,
                        std::string* contents) {
  // O_NONBLOCK: opening a FIFO without a writer must not block; the file type is
  // checked on the open descriptor (no race with a swap of the path).
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return Status::Error(path + ": cannot open for reading: " + std::strerror(errno));
  }
  struct stat info;
  if (::fstat(fd, &info) != 0) {
    ::close(fd);
    return Status::Error(path + ": cannot read its status");
  }
  if (S_ISDIR(info.st_mode)) {
    ::close(fd);
    return Status::Error(path + ": is a folder, expected a file");
  }
  if (!S_ISREG(info.st_mode)) {
    ::close(fd);
    return Status::Error(path + ": is " + (S_ISFIFO(info.st_mode)   ? "a pipe"
                                           : S_ISCHR(info.st_mode)  ? "a character device"
                                           : S_ISBLK(info.st_mode)  ? "a block device"
                                           : S_ISSOCK(info.st_mode) ? "a socket"
                                                                    : "a special file") +
                         ", expected a regular file");
  }
  if (info.st_size > max_bytes) {
    ::close(fd);
    return Status::Error(path + ": " + std::to_string(info.st_size) + " bytes, above the " +
                         std::to_string(max_bytes) + "-byte limit for an input file");
  }
  std::string buffer(static_cast<size_t>(info.st_size), '\0');
  size_t filled = 0;
  while (filled < buffer.size()) {
    const ssize_t got = ::read(fd, &buffer[filled], buffer.size() - filled);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const int error = errno;
      ::close(fd);
      return Status::Error(path + ": read error: " + std::strerror(error));
    }
    if (got == 0) break;  // shrank while reading: what is there
    filled += static_cast<size_t>(got);
  }
  ::close(fd);
  buffer.resize(filled);
  *contents = std::move(buffer);
  return Status::Ok();
}

void NormalizeText(std::string* text) {
  if (text->compare(0, 3, "\xEF\xBB\xBF") == 0) text->erase(0, 3);
  if (text->find('\r') == std::string::npos) return;
  std::string out;
  out.reserve(text->size());
  for (size_t i = 0; i < text->size(); ++i) {
    const char c = (*text)[i];
    if (c != '\r') {
      out += c;
    } else if (i + 1 < text->size() && (*text)[i + 1] == '\n') {
      continue;  // CR LF: the LF follows
    } else {
      out += '\n';  // CR alone (classic Mac line end)
    }
  }
  *text = std::move(out);
}

Status ReadTextFileToString(const std::string& path, std::string* contents) {
  SLDS_RETURN_IF_ERROR(ReadFileToString(path, contents));
  NormalizeText(contents);
  return Status::Ok();
}

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) return Status::Error(path + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      return Status::Error(path + ": write error");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    return Status::Error(path + ": cannot rename temporary file: " + reason);
  }
  return Status::Ok();
}

Status MakeDirectories(const std::string& path) {
  std::error_code error;
  std::filesystem::create_directories(path, error);
  if (error) return Status::Error(path + ": cannot create directory: " + error.message());
  return Status::Ok();
}

std::string PrintableExcerpt(const std::string& text, size_t max_length) {
  std::string result;
  for (size_t i = 0; i < text.size() && i < max_length; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      result += static_cast<char>(c);
    } else {
      char escaped[5];
      std::snprintf(escaped, sizeof(escaped), "\\x%02x", c);
      result += escaped;
    }
  }
  if (text.size() > max_length) result += "...";
  return result;
}

std::string FileStem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

namespace fs = std::filesystem;

namespace {

std::string Canonical(const std::string& path) {
  std::error_code error;
  fs::path absolute = fs::absolute(path, error);
  if (error) return path;
  fs::path canonical = fs::weakly_canonical(absolute, error);
  return error ? absolute.lexically_normal().string() : canonical.string();
}

bool SameFile(const std::string& a, const std::string& canonical_a, const std::string& b) {
  if (canonical_a == b) return true;
  std::error_code error;
  return fs::exists(a, error) && fs::exists(b, error) && fs::equivalent(a, b, error);
}

// Whether the canonical path lies inside (or is) the canonical folder.
bool IsInside(const std::string& path, const std::string& folder) {
  return path == folder ||
         (path.size() > folder.size() && path.compare(0, folder.size(), folder) == 0 &&
          (folder.back() == '/' || path[folder.size()] == '/'));
}

std::string ParentFolder(const std::string& path) {
  const std::string parent = fs::path(path).parent_path().string();
  return parent.empty() ? "." : parent;
}

// Removes the staging folders in folder whose process no longer exists (a run killed
// by SIGKILL, or by a second signal during its cleanup).
void SweepStaleStaging(const std::string& folder) {
  static const std::string kPrefix = ".slds-staging.";
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, kPrefix.size(), kPrefix) != 0) continue;
    const std::string digits = name.substr(kPrefix.size());
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code removed;
    fs::remove_all(entry.path(), removed);
  }
}

}  // namespace

OutputTransaction::~OutputTransaction() {
  if (!committed_) Abort();
}

void OutputTransaction::AddInput(const std::string& path) {
  std::error_code error;
  if (path.empty() || !fs::exists(path, error)) return;
  inputs_.push_back(Canonical(path));
}

void OutputTransaction::AddInputFolder(const std::string& path) {
  std::error_code error;
  if (path.empty() || !fs::is_directory(path, error)) return;
  input_folders_.push_back(Canonical(path));
}

Status OutputTransaction::CheckNotInputOrOutput(const std::string& path,
                                                const std::string& canonical) const {
  for (const std::string& input : inputs_) {
    if (SameFile(path, canonical, input)) {
      return Status::Error(path + ": is an input of this run; refusing to overwrite it");
    }
  }
  for (const std::string& output : outputs_) {
    if (output == canonical) return Status::Error(path + ": is already another output");
  }
  return Status::Ok();
}

Status OutputTransaction::StagingFolder(const std::string& target, std::string* staging) {
  const std::string key = Canonical(target);
  const auto it = staging_.find(key);
  if (it != staging_.end()) {
    *staging = it->second;
    return Status::Ok();
  }
  const std::string folder = target + "/.slds-staging." + std::to_string(::getpid());
  std::error_code error;
  fs::remove_all(folder, error);  // left by a killed run with the same pid
  SweepStaleStaging(target);
  if (!fs::create_directory(folder, error) || error) {
    return Status::Error("cannot write in folder " + target +
                         (error ? ": " + error.message() : std::string()));
  }
  staging_[key] = folder;
  *staging = folder;
  return Status::Ok();
}

Status OutputTransaction::AddFile(const std::string& path, std::string* staged) {
  if (path.empty()) return Status::Error("empty output path");
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::is_directory(status)) return Status::Error(path + ": is a folder, expected a file");
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    return Status::Error(path + ": exists and is not a regular file");
  }
  const std::string name = fs::path(path).filename().string();
  if (name.empty() || name == "." || name == "..") {
    return Status::Error(path + ": expected a file name");
  }
  const std::string canonical = Canonical(path);
  SLDS_RETURN_IF_ERROR(CheckNotInputOrOutput(path, canonical));
  // A symbolic link stays a link: its target is replaced.
  const std::string target_path = fs::is_symlink(fs::symlink_status(path, error)) ? canonical : path;
  const std::string parent = ParentFolder(target_path);
  if (!fs::is_directory(parent, error)) {
    // Inside a folder output that does not exist yet: staged with it.
    for (const auto& [staged_folder, final_folder] : renames_) {
      const std::string folder = Canonical(final_folder);
      if (IsInside(canonical, folder) && canonical != folder) {
        const fs::path inside = staged_folder / fs::path(canonical).lexically_relative(folder);
        fs::create_directories(inside.parent_path(), error);
        if (error) return Status::Error(path + ": cannot create its folder: " + error.message());
        *staged = inside.string();
        outputs_.push_back(canonical);
        renames_.emplace_back(*staged, path);
        return Status::Ok();
      }
    }
    return Status::Error(path + ": folder " + parent + " does not exist");
  }
  std::string staging;
  const Status made = StagingFolder(parent, &staging);
  if (!made.ok()) return made.WithContext(path);
  *staged = staging + "/" + name;
  outputs_.push_back(canonical);
  renames_.emplace_back(*staged, path);
  return Status::Ok();
}

Status OutputTransaction::AddFolder(const std::string& path, std::string* staged) {
  if (path.empty()) return Status::Error("empty output folder");
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::exists(status) && !fs::is_directory(status)) {
    return Status::Error(path + ": exists and is not a folder");
  }
  const std::string canonical = Canonical(path);
  SLDS_RETURN_IF_ERROR(CheckNotInputOrOutput(path, canonical));
  for (const std::string& input : input_folders_) {
    if (IsInside(canonical, input)) {
      return Status::Error(path + ": " +
                           (canonical == input ? std::string("is an input folder of this run")
                                               : "is inside the input folder " + input) +
                           "; refusing to write reports there");
    }
  }
  std::string staging;
  if (fs::is_directory(status)) {
    const Status made = StagingFolder(path, &staging);
    if (!made.ok()) return made.WithContext(path);
    *staged = staging;
  } else {
    // The nearest existing ancestor holds the staging folder; the new folder is moved
    // into place as a whole at commit.
    fs::path ancestor = fs::absolute(path, error).lexically_normal();
    if (ancestor.filename().empty()) ancestor = ancestor.parent_path();
    fs::path relative;
    while (!fs::exists(ancestor, error) && ancestor.has_parent_path() &&
           ancestor != ancestor.parent_path()) {
      relative = relative.empty() ? ancestor.filename() : ancestor.filename() / relative;
      ancestor = ancestor.parent_path();
    }
    if (!fs::is_directory(ancestor, error)) {
      return Status::Error(path + ": " + ancestor.string() + " is not a folder");
    }
    const Status made = StagingFolder(ancestor.string(), &staging);
    if (!made.ok()) return made.WithContext(path);
    // The folder the commit creates with one rename; it must still not exist then.
    new_folders_.push_back(Canonical((ancestor / *relative.begin()).string()));
    *staged = (fs::path(staging) / relative).string();
    fs::create_directories(*staged, error);
    if (error) return Status::Error(path + ": cannot create folder: " + error.message());
  }
  outputs_.push_back(canonical);
  renames_.emplace_back(*staged, path);
  return Status::Ok();
}

namespace {

// Whether the file or folder carries the immutable or append-only attribute (chattr +i,
// +a): such a file cannot be replaced and such a folder cannot gain or lose entries.
bool IsImmutable(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  int flags = 0;
  const bool got = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  ::close(fd);
  return got && (flags & (FS_IMMUTABLE_FL | FS_APPEND_FL)) != 0;
}

// Whether entries can be added to or replaced in the folder.
Status CheckFolderWritable(const fs::path& folder) {
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    return Status::Error(folder.string() + ": cannot write in this folder: " + std::strerror(errno));
  }
  if (IsImmutable(folder)) {
    return Status::Error(folder.string() + ": the folder is immutable (chattr +i); nothing moved");
  }
  return Status::Ok();
}

// Checks that moving the contents of staged into target replaces no input and no
// folder by a file (or the reverse), and that every file it replaces can be replaced.
// new_folders: the folders the run creates (they must still not exist).
Status CheckMove(const fs::path& staged, const fs::path& target,
                 const std::vector<std::string>& inputs,
                 const std::vector<std::string>& new_folders) {
  std::error_code iteration_error;
  SLDS_RETURN_IF_ERROR(CheckFolderWritable(target));
  for (const fs::directory_entry& entry : fs::directory_iterator(staged, iteration_error)) {
    std::error_code error;  // per entry: a destination that does not exist sets it
    const fs::path destination = target / entry.path().filename();
    const fs::file_status existing = fs::symlink_status(destination, error);
    if (entry.is_directory(error)) {
      const std::string canonical = Canonical(destination.string());
      const bool is_new = std::find(new_folders.begin(), new_folders.end(), canonical) !=
                          new_folders.end();
      if (is_new && fs::exists(existing)) {
        return Status::Error(destination.string() +
                             ": was created by another run meanwhile; nothing moved");
      }
      if (fs::exists(existing) && !fs::is_directory(fs::status(destination, error))) {
        return Status::Error(destination.string() + ": exists and is not a folder");
      }
      if (fs::is_directory(fs::status(destination, error))) {
        SLDS_RETURN_IF_ERROR(CheckMove(entry.path(), destination, inputs, new_folders));
      } else {
        // A new folder: everything inside it is new.
        for (const std::string& input : inputs) {
          if (IsInside(input, canonical)) {
            return Status::Error(destination.string() + ": would replace an input of this run");
          }
        }
      }
      continue;
    }
    if (fs::is_directory(fs::status(destination, error))) {
      return Status::Error(destination.string() + ": is a folder, expected a file");
    }
    const std::string canonical = Canonical(destination.string());
    for (const std::string& input : inputs) {
      if (SameFile(destination.string(), canonical, input)) {
        return Status::Error(destination.string() +
                             ": is an input of this run; refusing to overwrite it");
      }
    }
    if (fs::exists(existing) && IsImmutable(destination)) {
      return Status::Error(destination.string() +
                           ": cannot be replaced (immutable, chattr +i); nothing moved");
    }
  }
  if (iteration_error) return Status::Error(staged.string() + ": " + iteration_error.message());
  return Status::Ok();
}

// What one commit has done so far, to put it back if a later move fails.
struct MoveJournal {
  struct Step {
    fs::path destination;
    fs::path backup;  // the replaced file (a hard link), empty if destination was new
    bool folder = false;
  };
  std::vector<Step> steps;
  fs::path backup_folder;
  int backups = 0;

  // Undoes every step, last first: replaced files come back, new entries go.
  void Rollback() {
    for (auto it = steps.rbegin(); it != steps.rend(); ++it) {
      std::error_code error;
      if (!it->backup.empty()) {
        fs::rename(it->backup, it->destination, error);
      } else if (it->folder) {
        fs::remove_all(it->destination, error);
      } else {
        fs::remove(it->destination, error);
      }
    }
    steps.clear();
  }
};

// rename(2) that fails if to exists (two runs creating the same new folder: the second
// must not merge its files into the first's).
bool RenameNoReplace(const fs::path& from, const fs::path& to, std::string* reason) {
#ifdef RENAME_NOREPLACE
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) {
    return true;
  }
  if (errno != EINVAL && errno != ENOSYS) {
    *reason = errno == EEXIST ? "was created by another run meanwhile" : std::strerror(errno);
    return false;
  }
#endif
  std::error_code error;
  if (fs::exists(fs::symlink_status(to, error))) {
    *reason = "was created by another run meanwhile";
    return false;
  }
  fs::rename(from, to, error);
  if (error) *reason = error.message();
  return !error;
}

Status Move(const fs::path& staged, const fs::path& target,
            const std::vector<std::string>& new_folders, MoveJournal* journal) {
  std::error_code error;
  std::vector<fs::path> entries;
  for (const fs::directory_entry& entry : fs::directory_iterator(staged, error)) {
    if (entry.path() == journal->backup_folder) continue;
    entries.push_back(entry.path());
  }
  if (error) return Status::Error(staged.string() + ": " + error.message());
  for (const fs::path& entry : entries) {
    const fs::path destination = target / entry.filename();
    const bool folder = fs::is_directory(entry, error);
    const bool is_new_folder =
        folder && std::find(new_folders.begin(), new_folders.end(),
                            Canonical(destination.string())) != new_folders.end();
    if (folder && !is_new_folder && fs::is_directory(destination, error)) {
      SLDS_RETURN_IF_ERROR(Move(entry, destination, new_folders, journal));
      continue;
    }
    MoveJournal::Step step{destination, fs::path(), folder};
    if (!folder && fs::exists(fs::symlink_status(destination, error))) {
      // Keep the replaced file (a hard link, so destination never disappears) until
      // the whole commit has succeeded.
      step.backup = journal->backup_folder / std::to_string(journal->backups++);
      if (::link(destination.c_str(), step.backup.c_str()) != 0) {
        return Status::Error(destination.string() + ": cannot be replaced: " +
                             std::strerror(errno));
      }
    }
    if (folder || step.backup.empty()) {
      std::string reason;
      if (!RenameNoReplace(entry, destination, &reason)) {
        if (!step.backup.empty()) fs::remove(step.backup, error);
        return Status::Error(destination.string() + ": " + reason + "; nothing moved");
      }
    } else {
      fs::rename(entry, destination, error);
      if (error) {
        fs::remove(step.backup, error);
        return Status::Error(destination.string() + ": cannot move into place: " +
                             error.message() + "; nothing moved");
      }
    }
    journal->steps.push_back(step);
  }
  return Status::Ok();
}

}  // namespace

Status OutputTransaction::Commit() {
  // Every check first: no move starts unless all of them can be made.
  for (const auto& [target, staging] : staging_) {
    const Status checked = CheckMove(staging, target, inputs_, new_folders_);
    if (!checked.ok()) {
      Abort();
      return checked;
    }
  }
  std::vector<MoveJournal> journals(staging_.size());
  size_t index = 0;
  for (const auto& [target, staging] : staging_) {
    MoveJournal& journal = journals[index++];
    journal.backup_folder = fs::path(staging) / ".slds-replaced";
    std::error_code error;
    fs::create_directory(journal.backup_folder, error);
    Status moved = error ? Status::Error(staging + ": " + error.message())
                         : Move(staging, target, new_folders_, &journal);
    if (!moved.ok()) {
      // Put back what moved, in every folder, last first.
      for (size_t k = index; k-- > 0;) journals[k].Rollback();
      Abort();
      return moved;
    }
  }
  for (const auto& [target, staging] : staging_) {
    std::error_code error;
    fs::remove_all(staging, error);
  }
  committed_ = true;
  staging_.clear();
  return Status::Ok();
}

void OutputTransaction::Abort() {
  for (const auto& [target, staging] : staging_) {
    std::error_code error;
    fs::remove_all(staging, error);
  }
  staging_.clear();
}

std::string OutputTransaction::FinalPath(const std::string& text) const {
  std::string result = text;
  // Longest staged paths first, so a folder's files map before the folder.
  std::vector<std::pair<std::string, std::string>> renames = renames_;
  std::sort(renames.begin(), renames.end(), [](const auto& a, const auto& b) {
    return a.first.size() > b.first.size();
  });
  for (const auto& [staged, final_path] : renames) {
    for (size_t at = result.find(staged); at != std::string::npos;
         at = result.find(staged, at + final_path.size())) {
      result.replace(at, staged.size(), final_path);
    }
  }
  return result;
}

}  // namespace slds
