#include "slds/models/file_util.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace slds {

Status ReadFileToString(const std::string& path, std::string* contents) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    return Status::Error(path + ": is a folder, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Status::Error(path + ": read error");
  *contents = buffer.str();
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

}  // namespace

OutputTransaction::~OutputTransaction() {
  if (!committed_) Abort();
}

void OutputTransaction::AddInput(const std::string& path) {
  std::error_code error;
  if (path.empty() || !fs::exists(path, error)) return;
  inputs_.push_back(Canonical(path));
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
    *staged = (fs::path(staging) / relative).string();
    fs::create_directories(*staged, error);
    if (error) return Status::Error(path + ": cannot create folder: " + error.message());
  }
  outputs_.push_back(canonical);
  renames_.emplace_back(*staged, path);
  return Status::Ok();
}

namespace {

// Checks that moving the contents of staged into target replaces no input and no
// folder by a file (or the reverse).
Status CheckMove(const fs::path& staged, const fs::path& target,
                 const std::vector<std::string>& inputs) {
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(staged, error)) {
    const fs::path destination = target / entry.path().filename();
    const fs::file_status existing = fs::status(destination, error);
    if (entry.is_directory(error)) {
      if (fs::exists(existing) && !fs::is_directory(existing)) {
        return Status::Error(destination.string() + ": exists and is not a folder");
      }
      if (fs::is_directory(existing)) {
        SLDS_RETURN_IF_ERROR(CheckMove(entry.path(), destination, inputs));
      } else {
        // A new folder: everything inside it is new.
        for (const std::string& input : inputs) {
          if (IsInside(input, Canonical(destination.string()))) {
            return Status::Error(destination.string() + ": would replace an input of this run");
          }
        }
      }
      continue;
    }
    if (fs::is_directory(existing)) {
      return Status::Error(destination.string() + ": is a folder, expected a file");
    }
    const std::string canonical = Canonical(destination.string());
    for (const std::string& input : inputs) {
      if (SameFile(destination.string(), canonical, input)) {
        return Status::Error(destination.string() +
                             ": is an input of this run; refusing to overwrite it");
      }
    }
  }
  if (error) return Status::Error(staged.string() + ": " + error.message());
  return Status::Ok();
}

Status Move(const fs::path& staged, const fs::path& target) {
  std::error_code error;
  std::vector<fs::path> entries;
  for (const fs::directory_entry& entry : fs::directory_iterator(staged, error)) {
    entries.push_back(entry.path());
  }
  if (error) return Status::Error(staged.string() + ": " + error.message());
  for (const fs::path& entry : entries) {
    const fs::path destination = target / entry.filename();
    if (fs::is_directory(entry, error) && fs::is_directory(destination, error)) {
      SLDS_RETURN_IF_ERROR(Move(entry, destination));
      fs::remove(entry, error);
      continue;
    }
    fs::rename(entry, destination, error);
    if (error) {
      return Status::Error(destination.string() + ": cannot move into place: " +
                           error.message());
    }
  }
  return Status::Ok();
}

}  // namespace

Status OutputTransaction::Commit() {
  for (const auto& [target, staging] : staging_) {
    const Status checked = CheckMove(staging, target, inputs_);
    if (!checked.ok()) {
      Abort();
      return checked;
    }
  }
  for (const auto& [target, staging] : staging_) {
    const Status moved = Move(staging, target);
    if (!moved.ok()) {
      Abort();
      return moved;
    }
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
