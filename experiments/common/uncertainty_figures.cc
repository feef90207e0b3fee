#include "experiments/common/uncertainty_figures.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "slds/base/gnuplot.h"

namespace slds {

Status WriteBandFigure(const GaitClip& clip, const ClipPredictions& predictions,
                       const std::vector<int>& horizons, int horizon_index,
                       const std::vector<std::string>& channels, int first_frame,
                       const std::string& png_path, const IntervalCalibration& calibration) {
  if (horizon_index < 0 || horizon_index >= static_cast<int>(horizons.size())) {
    return Status::Error("band figure: no horizon " + std::to_string(horizon_index));
  }
  for (const char* name : {"switching", "linear", "switching_sd", "linear_sd"}) {
    if (!predictions.count(name)) return Status::Error(std::string("band figure: no ") + name);
  }
  const int k = horizons[horizon_index];
  const std::vector<double>& levels = IntervalLevels();
  const size_t l50 = std::find(levels.begin(), levels.end(), 0.5) - levels.begin();
  const size_t l95 = std::find(levels.begin(), levels.end(), 0.95) - levels.begin();
  std::ostringstream script;
  script << "set multiplot layout " << channels.size() << ",2 title "
         << GnuplotQuote(clip.name() + ": " + std::to_string(k) + "-frame-ahead predictions, 50 % and 95 % bands")
         << "\nset key top left font ',8'\nset xlabel 'frame'\nset ylabel 'degrees'\n";
  int block = 0;
  for (const std::string& channel : channels) {
    const auto it = std::find(clip.angle_names.begin(), clip.angle_names.end(), channel);
    if (it == clip.angle_names.end()) {
      return Status::Error("band figure: channel " + channel + " not in " + clip.name());
    }
    const int c = static_cast<int>(it - clip.angle_names.begin());
    for (const std::string model : {"switching", "linear"}) {
      const Eigen::MatrixXd& mean = predictions.at(model)[horizon_index];
      const Eigen::MatrixXd& sd = predictions.at(model + "_sd")[horizon_index];
      const std::vector<double> q = calibration.predictor == model ? calibration.HalfWidths(k) : GaussianHalfWidths();
      const double z50 = q[l50], z95 = q[l95];
      std::vector<double> frame, truth, m, lo95, hi95, lo50, hi50;
      for (int t = first_frame; t + k < clip.num_frames(); ++t) {
        if (!std::isfinite(mean(c, t)) || !std::isfinite(sd(c, t))) continue;
        frame.push_back(t + k);
        truth.push_back(clip.angles(c, t + k));
        m.push_back(mean(c, t));
        lo95.push_back(mean(c, t) - z95 * sd(c, t));
        hi95.push_back(mean(c, t) + z95 * sd(c, t));
        lo50.push_back(mean(c, t) - z50 * sd(c, t));
        hi50.push_back(mean(c, t) + z50 * sd(c, t));
      }
      std::vector<Eigen::VectorXd> columns;
      for (const std::vector<double>* v : {&frame, &truth, &m, &lo95, &hi95, &lo50, &hi50}) {
        columns.push_back(Eigen::Map<const Eigen::VectorXd>(v->data(), v->size()));
      }
      const std::string name = "d" + std::to_string(block++);
      script << GnuplotDataBlock(name, columns) << "set title " << GnuplotQuote(model + ", " + channel) << "\n"
             << "plot $" << name << " using 1:4:5 with filledcurves lc rgb '#cfe0f5' title '95 %', "
             << "$" << name << " using 1:6:7 with filledcurves lc rgb '#8fb8e8' title '50 %', "
             << "$" << name << " using 1:3 with lines lc rgb '#1f4e9a' lw 1.5 title 'prediction', "
             << "$" << name << " using 1:2 with lines lc rgb 'black' lw 1.5 title 'truth'\n";
    }
  }
  script << "unset multiplot\n";
  PlotOptions options;
  options.width = 1400;
  options.height = 450 * static_cast<int>(channels.size());
  return RenderGnuplotPng(script.str(), png_path, options);
}

Status WriteCalibrationFigure(const IntervalScores& scores, const std::string& png_path) {
  const std::vector<double>& levels = IntervalScores::Levels();
  std::ostringstream script;
  script << "set title 'Calibration of the predictive intervals (held-out clips)'\n"
         << "set xlabel 'nominal coverage'\nset ylabel 'empirical coverage'\n"
         << "set xrange [0:1]\nset yrange [0:1]\nset key bottom right\nset size square\n";
  std::vector<std::string> plots = {"x with lines lc rgb 'gray' dt 2 title 'ideal'"};
  int block = 0;
  for (const std::string& predictor : scores.Predictors()) {
    for (int k : scores.Horizons()) {
      std::vector<Eigen::VectorXd> columns(2, Eigen::VectorXd(levels.size()));
      for (size_t l = 0; l < levels.size(); ++l) {
        columns[0](l) = levels[l];
        columns[1](l) = scores.Coverage(predictor, k, levels[l]);
      }
      const std::string name = "c" + std::to_string(block++);
      script << GnuplotDataBlock(name, columns);
      plots.push_back("$" + name + " using 1:2 with linespoints " +
                      std::string(predictor == "switching" ? "dt 1" : "dt 3") + " title " +
                      GnuplotQuote(predictor + " k=" + std::to_string(k)));
    }
  }
  script << "plot ";
  for (size_t p = 0; p < plots.size(); ++p) script << (p ? ", " : "") << plots[p];
  script << "\n";
  PlotOptions options;
  options.width = 800;
  options.height = 800;
  return RenderGnuplotPng(script.str(), png_path, options);
}

}  // namespace slds
