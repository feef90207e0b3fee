// Pictures of motion: a stick-figure filmstrip (frames side by side, as in the paper's
// Figure 4) and a plot of chosen channels over time with the contacts marked. Both are
// gnuplot scripts rendered to PNG through base/gnuplot.h.
//
// Filmstrip: the skeleton seen from the side. Each drawn frame is projected on the
// vertical plane of the direction of travel (the root's overall horizontal
// displacement): horizontal axis = distance along travel relative to that frame's root
// plus k * spacing_m for the k-th drawn frame, vertical axis = height (y). Left limbs
// are blue, right limbs red, the trunk, neck and head black.
//
//   slds::FilmstripOptions options;
//   options.num_frames = 10;                         // evenly spaced over the clip
//   SLDS_RETURN_IF_ERROR(slds::RenderFilmstrip(skeleton, motion, options, "strip.png"));
//   slds::ChannelPlotOptions plot;
//   plot.channels = {"lfemur.rx", "rfemur.rx"};
//   SLDS_RETURN_IF_ERROR(slds::RenderChannelPlot(sequence, reference, plot, "hips.png"));
#ifndef SLDS_MOCAP_FIGURES_H_
#define SLDS_MOCAP_FIGURES_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/sequence.h"

namespace slds {

struct FilmstripOptions {
  // Frames to draw (0-based); when empty, num_frames frames evenly spaced over the clip.
  std::vector<int> frames;
  int num_frames = 8;
  double spacing_m = 0.7;     // Horizontal gap between drawn frames.
  int height_pixels = 420;    // Width follows from the number of frames.
  std::string title;
  bool IsValid(std::string* error) const;
};

Status RenderFilmstrip(const Skeleton& skeleton, const Motion& motion,
                       const FilmstripOptions& options, const std::string& png_path);

// Two filmstrips stacked in one PNG: top (e.g. a training clip) above bottom (e.g. a
// synthesis), each with its own options (frames, title).
Status RenderFilmstripComparison(const Skeleton& top_skeleton, const Motion& top,
                                 const FilmstripOptions& top_options,
                                 const Skeleton& bottom_skeleton, const Motion& bottom,
                                 const FilmstripOptions& bottom_options,
                                 const std::string& png_path);

// Animated side-by-side (a GIF, base/gnuplot.h RenderGnuplotGif): panels of motions
// (e.g. a training clip, the switching and the linear model's synthesis) played
// together, each seen from the side along its own overall direction of travel, the
// camera following its root horizontally, its floor drawn as a line (the plane's
// height under the root). Frame k of the animation shows frame k * frame_step of every
// panel (a shorter motion holds its last frame); frames over the longest panel, at
// most max_frames.
struct AnimationPanel {
  const Skeleton* skeleton = nullptr;
  const Motion* motion = nullptr;
  Eigen::Vector3d floor = Eigen::Vector3d::Zero();  // y = f0 + f1 x + f2 z, metres
  std::string title;
};
struct AnimationOptions {
  int frame_step = 4;            // 4 at 120 Hz: 30 pictures per second
  int max_frames = 240;
  int delay_centiseconds = 0;    // 0: real time (100 frame_step / sample rate)
  int panel_width = 320;
  int height = 360;
  std::string title;
  bool IsValid(std::string* error) const;
};
Status RenderAnimation(const std::vector<AnimationPanel>& panels, const AnimationOptions& options,
                       const std::string& gif_path);

// Foot plot: the height above the floor plane y = f0 + f1 x + f2 z and the horizontal
// speed (central differences) of each foot's ball point against time, two panels,
// with stance frames (a 2 x T mask, row 0 left; may be empty) shaded.
struct FootPlotOptions {
  std::string left_ball_bone = "lfoot";
  std::string right_ball_bone = "rfoot";
  Eigen::Vector3d floor = Eigen::Vector3d::Zero();
  int width = 1000;
  int height = 600;
  std::string title;
  bool IsValid(std::string* error) const;
};

Status RenderFootPlot(const Skeleton& skeleton, const Motion& motion,
                      const Eigen::Matrix<bool, 2, Eigen::Dynamic>& stance,
                      const FootPlotOptions& options, const std::string& png_path);

struct ChannelPlotOptions {
  std::vector<std::string> channels = {"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"};
  int width = 1000;
  int height = 500;
  std::string title;
  bool IsValid(std::string* error) const;
};

// Channels over time (seconds); heel strikes as solid vertical lines and toe-offs as
// dashed ones (blue left, red right); contact intervals as bars under the curves.
// reference may have no events (then nothing is marked).
Status RenderChannelPlot(const Sequence& sequence, const ContactReference& reference,
                         const ChannelPlotOptions& options, const std::string& png_path);

}  // namespace slds

#endif  // SLDS_MOCAP_FIGURES_H_
