// A figure like the paper's Figures 2 and 3: the detection channels on top, the
// residual column norm |E_hat(:, s - i)| below (aligned to samples, so a peak sits on
// its switch), detected switches as solid red lines and reference switches as dashed
// blue lines in both panels. Written as PNG through base/gnuplot.h.
//
//   slds::DetectionFigure figure;
//   figure.title = "35_01 walk";
//   figure.channels = selected;                  // Sequence with the plotted channels
//   figure.residual = detection.residual.signal;
//   figure.detected = detection.switches;
//   figure.reference = reference_heel_strikes;
//   slds::Status status = slds::RenderDetectionFigure(figure, "35_01.png");
#ifndef SLDS_DETECTION_DETECTION_FIGURE_H_
#define SLDS_DETECTION_DETECTION_FIGURE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/sequence.h"

namespace slds {

struct DetectionFigure {
  std::string title;
  Sequence channels;           // m x T, plotted on top
  Eigen::VectorXd residual;    // length T
  std::vector<int> detected;   // samples
  std::vector<int> reference;  // samples (may be empty)
  int width = 1200;
  int height = 700;
};

Status RenderDetectionFigure(const DetectionFigure& figure, const std::string& png_path);

}  // namespace slds

#endif  // SLDS_DETECTION_DETECTION_FIGURE_H_
