#include "slds/base/gnuplot.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <glog/logging.h>

#include "slds/base/file_util.h"

namespace slds {

Status CheckGnuplotAvailable() {
  const char* path = std::getenv("PATH");
  const std::string directories = path == nullptr ? "" : path;
  size_t start = 0;
  while (start <= directories.size()) {
    const size_t colon = directories.find(':', start);
    std::string directory = directories.substr(
        start, colon == std::string::npos ? std::string::npos : colon - start);
    if (directory.empty()) directory = ".";  // an empty PATH entry is the working folder
    if (::access((directory + "/gnuplot").c_str(), X_OK) == 0) return Status::Ok();
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return Status::Error("gnuplot is not on PATH (apt-get install gnuplot-nox)");
}

std::string GnuplotQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

std::string GnuplotDataBlock(const std::string& name,
                             const std::vector<Eigen::VectorXd>& columns) {
  CHECK(!columns.empty());
  std::string text = "$" + name + " << EOD\n";
  char buffer[32];
  for (Eigen::Index row = 0; row < columns[0].size(); ++row) {
    for (size_t j = 0; j < columns.size(); ++j) {
      CHECK_EQ(columns[j].size(), columns[0].size());
      std::snprintf(buffer, sizeof(buffer), j == 0 ? "%.9g" : " %.9g", columns[j](row));
      text += buffer;
    }
    text += '\n';
  }
  return text + "EOD\n";
}

namespace {

// Runs the script with the terminal line, output to png_path (atomically).
Status RenderGnuplot(const std::string& terminal, const std::string& script,
                     const std::string& png_path, const PlotOptions& options) {
  const size_t dot = png_path.rfind('.');
  const std::string extension = dot == std::string::npos ? "" : png_path.substr(dot);
  const std::string temporary_png = png_path + ".tmp." + std::to_string(::getpid()) + extension;
  const std::string script_path = png_path + ".gp";
  const std::string full_script = terminal + "\nset output " + GnuplotQuote(temporary_png) +
                                  "\n" + script + "\nunset output\n";
  SLDS_RETURN_IF_ERROR(WriteFileAtomically(script_path, full_script));
  const std::string log_path = png_path + ".log";
  const std::string command = "gnuplot " + GnuplotQuote(script_path) + " > " +
                              GnuplotQuote(log_path) + " 2>&1";
  const int rc = std::system(command.c_str());
  std::string log;
  // The log only adds gnuplot's own words to an error; an unreadable one stays empty.
  if (!ReadFileToString(log_path, &log).ok()) log.clear();
  std::remove(log_path.c_str());
  if (!options.keep_script) std::remove(script_path.c_str());
  if (rc != 0) {
    std::remove(temporary_png.c_str());
    if (WIFEXITED(rc) && WEXITSTATUS(rc) == 127) {
      return Status::Error(png_path + ": gnuplot is not installed (apt-get install gnuplot-nox)");
    }
    const size_t newline = log.find('\n', log.find_first_not_of('\n'));
    return Status::Error(png_path + ": gnuplot failed: " + log.substr(0, newline));
  }
  if (std::rename(temporary_png.c_str(), png_path.c_str()) != 0) {
    std::remove(temporary_png.c_str());
    return Status::Error(png_path + ": cannot write the figure");
  }
  return Status::Ok();
}

}  // namespace

Status RenderGnuplotPng(const std::string& script, const std::string& png_path,
                        const PlotOptions& options) {
  return RenderGnuplot("set terminal pngcairo size " + std::to_string(options.width) + "," +
                           std::to_string(options.height) + " font " + GnuplotQuote(options.font) +
                           " noenhanced",
                       script, png_path, options);
}

Status RenderGnuplotGif(const std::string& script, const std::string& gif_path,
                        int delay_centiseconds, const PlotOptions& options) {
  if (delay_centiseconds < 1 || delay_centiseconds > 10000) {
    return Status::Error(gif_path + ": the frame delay must be 1 to 10000 centiseconds");
  }
  return RenderGnuplot("set terminal gif animate delay " + std::to_string(delay_centiseconds) +
                           " loop 0 optimize size " + std::to_string(options.width) + "," +
                           std::to_string(options.height) + " noenhanced",
                       script, gif_path, options);
}

}  // namespace slds
