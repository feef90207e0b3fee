// Figures: renders a gnuplot script to a PNG file.
//
// The library draws every figure (the paper's Figures 1-5, filmstrips, ablation plots)
// with gnuplot, which Debian packages as gnuplot-nox. Put the data in the script as
// inline data blocks ($name << EOD ... EOD) so a figure is one self-contained text
// that can be kept beside the PNG and re-run. The PNG is written atomically.
//
//   std::string script = "$d << EOD\n0 0\n1 1\nEOD\nplot $d with lines title 'y'\n";
//   slds::PlotOptions options;
//   options.width = 800;
//   slds::Status status = slds::RenderGnuplotPng(script, "line.png", options);
#ifndef SLDS_BASE_GNUPLOT_H_
#define SLDS_BASE_GNUPLOT_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

struct PlotOptions {
  int width = 1000;   // pixels
  int height = 600;   // pixels
  std::string font = "sans,10";
  // Also keep the script next to the PNG as PATH.gp (so the figure can be re-made).
  bool keep_script = true;
};

// Ok when an executable "gnuplot" is on PATH (what RenderGnuplotPng runs), else an error
// "gnuplot is not on PATH (apt-get install gnuplot-nox)". Programs call it before any
// work when asked for a PNG, so that a figure that cannot be drawn fails at once.
Status CheckGnuplotAvailable();

// Runs gnuplot on the script with a pngcairo terminal and the output set. Fails with a
// clear message if gnuplot is not installed or reports an error.
Status RenderGnuplotPng(const std::string& script, const std::string& png_path,
                        const PlotOptions& options = PlotOptions());

// The same with gnuplot's animated GIF terminal (libgd): every plot command of the
// script is one frame, shown for delay_centiseconds; the animation loops.
Status RenderGnuplotGif(const std::string& script, const std::string& gif_path,
                        int delay_centiseconds, const PlotOptions& options = PlotOptions());

// An inline data block: "$name << EOD\n" then one line per row of columns, "EOD\n".
// Column j of the block is columns[j]; all must have the same length.
std::string GnuplotDataBlock(const std::string& name,
                             const std::vector<Eigen::VectorXd>& columns);

// Quotes text for a gnuplot string literal (single quotes, escaped).
std::string GnuplotQuote(const std::string& text);

}  // namespace slds

#endif  // SLDS_BASE_GNUPLOT_H_
