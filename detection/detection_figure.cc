#include "slds/detection/detection_figure.h"

#include "slds/base/gnuplot.h"

namespace slds {

Status RenderDetectionFigure(const DetectionFigure& figure, const std::string& png_path) {
  const int T = figure.channels.num_frames();
  if (T == 0 || figure.residual.size() != T) {
    return Status::Error(png_path + ": figure needs channels and a residual of the same "
                         "length");
  }
  Eigen::VectorXd frames(T);
  for (int t = 0; t < T; ++t) frames(t) = t;
  std::vector<Eigen::VectorXd> columns = {frames};
  for (int c = 0; c < figure.channels.num_channels(); ++c) {
    columns.push_back(figure.channels.samples.row(c).transpose());
  }
  std::string script = GnuplotDataBlock("angles", columns);
  script += GnuplotDataBlock("residual", {frames, figure.residual});
  std::string marks;
  for (int s : figure.detected) {
    marks += "set arrow from " + std::to_string(s) +
             ", graph 0 to " + std::to_string(s) +
             ", graph 1 nohead lc rgb '#d62728' lw 1.5\n";
  }
  for (int s : figure.reference) {
    marks += "set arrow from " + std::to_string(s) +
             ", graph 0 to " + std::to_string(s) +
             ", graph 1 nohead lc rgb '#1f77b4' lw 1.5 dt 2\n";
  }
  script += "set multiplot layout 2,1 title " + GnuplotQuote(figure.title) + "\n";
  script += "set xrange [0:" + std::to_string(T - 1) + "]\nset grid\n" + marks;
  script += "set ylabel 'channels'\nset key outside right\nplot ";
  for (int c = 0; c < figure.channels.num_channels(); ++c) {
    script += std::string(c ? ", " : "") + "$angles using 1:" + std::to_string(c + 2) +
              " with lines lw 1.2 title " + GnuplotQuote(figure.channels.channel_names[c]);
  }
  script += "\nset ylabel '|E_hat(:, s - i)|'\nset xlabel 'sample (red: detected, blue "
            "dashed: reference)'\n";
  script += "plot $residual using 1:2 with lines lc rgb 'black' title 'residual'\n";
  script += "unset multiplot\n";
  PlotOptions options;
  options.width = figure.width;
  options.height = figure.height;
  return RenderGnuplotPng(script, png_path, options);
}

}  // namespace slds
