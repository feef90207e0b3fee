#include "slds/mocap/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "slds/base/gnuplot.h"
#include "slds/base/option_checks.h"
#include "slds/base/string_printf.h"
#include "slds/mocap/kinematics.h"

namespace slds {
namespace {

std::string Number(double value) { return StringPrintf("%.6g", value); }

// 0 = left limb, 1 = right limb, 2 = trunk/head (by the CMU naming: l*/r* prefix).
int LimbOf(const std::string& name) {
  if (name.size() > 1 && name[0] == 'l' && name != "lowerback" && name != "lowerneck") return 0;
  if (name.size() > 1 && name[0] == 'r' && name != "root") return 1;
  return 2;
}

// The gnuplot script rendered as a width x height PNG.
Status RenderPng(const std::string& script, const std::string& png_path, int width, int height) {
  PlotOptions plot;
  plot.width = width;
  plot.height = height;
  return RenderGnuplotPng(script, png_path, plot);
}

// The checked options' figure of motion needs its joint positions and at least min_frames
// frames (too_few: the error otherwise); name is the options type's, for the error.
template <typename Options>
Status PoseForFigure(const Skeleton& skeleton, const Motion& motion, const Options& options, const char* name,
                     int min_frames, const std::string& too_few, JointPositions* joints) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(std::string(name) + ": " + error);
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, motion, joints));
  if (joints->num_frames() < min_frames) return Status::Error(too_few);
  return Status::Ok();
}

}  // namespace

bool FilmstripOptions::IsValid(std::string* error) const {
  if (frames.empty() && (num_frames < 1 || num_frames > 100)) {
    return InvalidOption(error, "num_frames must be in [1, 100]");
  }
  if (!(spacing_m > 0.0) || height_pixels < 100 || height_pixels > 4000) {
    return InvalidOption(error, "spacing_m must be > 0 and height_pixels in [100, 4000]");
  }
  return true;
}

bool ChannelPlotOptions::IsValid(std::string* error) const {
  if (channels.empty()) return InvalidOption(error, "channels must not be empty");
  if (width < 100 || height < 100 || width > 8000 || height > 8000) {
    return InvalidOption(error, "width and height must be in [100, 8000]");
  }
  return true;
}

namespace {

// The gnuplot commands of one filmstrip panel (data blocks named with `prefix`); the
// panel's x and y ranges in *x_range, *y_range.
Status FilmstripPanel(const Skeleton& skeleton, const Motion& motion,
                      const FilmstripOptions& options, const std::string& prefix,
                      std::string* script, Eigen::Vector2d* x_range, Eigen::Vector2d* y_range) {
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(PoseForFigure(skeleton, motion, options, "FilmstripOptions", 1,
                                     "filmstrip: the motion has no frames", &joints));
  const int n = motion.num_frames();
  std::vector<int> frames = options.frames;
  if (frames.empty()) {
    const int count = std::min(options.num_frames, n);
    for (int k = 0; k < count; ++k) {
      frames.push_back(count == 1 ? 0 : static_cast<int>(std::lround(k * (n - 1.0) / (count - 1))));
    }
  }
  for (const int t : frames) {
    if (t < 0 || t >= n) {
      return Status::Error("filmstrip: frame " + std::to_string(t) + " is outside [0, " +
                           std::to_string(n) + ")");
    }
  }
  const Eigen::Matrix3Xd& root = joints.positions[0];
  Eigen::Vector2d travel(root(0, n - 1) - root(0, 0), root(2, n - 1) - root(2, 0));
  if (travel.norm() < 1e-6) travel = Eigen::Vector2d(1.0, 0.0);  // Standing: view along x.
  travel.normalize();
  std::string blocks[3];
  double min_y = 0.0, max_y = 0.0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const int t = frames[k];
    const double shift = k * options.spacing_m;
    auto u = [&](const Eigen::Vector3d& p) {
      return travel.dot(Eigen::Vector2d(p[0] - root(0, t), p[2] - root(2, t))) + shift;
    };
    for (int b = 1; b < skeleton.num_bones(); ++b) {
      const Bone& bone = skeleton.bones[b];
      const Eigen::Vector3d a = joints.positions[bone.parent].col(t);
      const Eigen::Vector3d e = joints.positions[b].col(t);
      std::string& block = blocks[LimbOf(bone.name)];
      block += Number(u(a)) + " " + Number(a[1]) + "\n" + Number(u(e)) + " " + Number(e[1]) +
               "\n\n";
      min_y = std::min({min_y, a[1], e[1]});
      max_y = std::max({max_y, a[1], e[1]});
    }
  }
  std::string text;
  const char* names[3] = {"left", "right", "trunk"};
  for (int i = 0; i < 3; ++i) {
    text += "$" + prefix + names[i] + " << EOD\n" + blocks[i] + "EOD\n";
  }
  const double x_min = -0.5 * options.spacing_m - 0.3;
  const double x_max = (frames.size() - 0.5) * options.spacing_m + 0.3;
  const double y_min = min_y - 0.05, y_max = max_y + 0.1;
  text += options.title.empty() ? "unset title\n" : "set title " + GnuplotQuote(options.title) + "\n";
  text += "set size ratio -1\nunset key\nunset ytics\nset xtics format ''\nunset label\nunset arrow\n";
  text += "set xrange [" + Number(x_min) + ":" + Number(x_max) + "]\n";
  text += "set yrange [" + Number(y_min) + ":" + Number(y_max) + "]\n";
  text += "set arrow from " + Number(x_min) + ",0 to " + Number(x_max) +
          ",0 nohead lc rgb 'gray50'\n";
  for (size_t k = 0; k < frames.size(); ++k) {
    text += "set label " + GnuplotQuote(std::to_string(frames[k])) + " at " +
            Number(k * options.spacing_m) + "," + Number(y_min + 0.02) + " center\n";
  }
  text += "plot $" + prefix + "trunk with lines lw 3 lc rgb 'black', $" + prefix +
          "left with lines lw 3 lc rgb '#1f5fbf', $" + prefix +
          "right with lines lw 3 lc rgb '#d62728'\n";
  *script = text;
  *x_range = Eigen::Vector2d(x_min, x_max);
  *y_range = Eigen::Vector2d(y_min, y_max);
  return Status::Ok();
}

}  // namespace

Status RenderFilmstrip(const Skeleton& skeleton, const Motion& motion,
                       const FilmstripOptions& options, const std::string& png_path) {
  std::string script;
  Eigen::Vector2d x, y;
  SLDS_RETURN_IF_ERROR(FilmstripPanel(skeleton, motion, options, "", &script, &x, &y));
  PlotOptions plot;
  plot.height = options.height_pixels;
  const double aspect = (x[1] - x[0]) / (y[1] - y[0]);
  plot.width = std::max(200, std::min(8000, static_cast<int>(options.height_pixels * aspect)));
  return RenderGnuplotPng(script, png_path, plot);
}

Status RenderFilmstripComparison(const Skeleton& top_skeleton, const Motion& top,
                                 const FilmstripOptions& top_options,
                                 const Skeleton& bottom_skeleton, const Motion& bottom,
                                 const FilmstripOptions& bottom_options,
                                 const std::string& png_path) {
  std::string upper, lower;
  Eigen::Vector2d x0, y0, x1, y1;
  SLDS_RETURN_IF_ERROR(FilmstripPanel(top_skeleton, top, top_options, "top", &upper, &x0, &y0));
  SLDS_RETURN_IF_ERROR(FilmstripPanel(bottom_skeleton, bottom, bottom_options, "bottom", &lower, &x1, &y1));
  PlotOptions plot;
  plot.height = 2 * top_options.height_pixels;
  const double aspect = std::max(x0[1] - x0[0], x1[1] - x1[0]) / std::max(y0[1] - y0[0], y1[1] - y1[0]);
  plot.width = std::max(200, std::min(8000, static_cast<int>(top_options.height_pixels * aspect)));
  return RenderGnuplotPng("set multiplot layout 2,1\n" + upper + lower + "unset multiplot\n",
                          png_path, plot);
}

bool AnimationOptions::IsValid(std::string* error) const {
  if (frame_step < 1 || max_frames < 1 || delay_centiseconds < 0 || panel_width < 50 ||
      height < 50 || panel_width > 4000 || height > 4000) {
    return InvalidOption(
        error,
        "frame_step and max_frames must be >= 1, delay_centiseconds >= 0, panel_width and "
        "height in [50, 4000]");
  }
  return true;
}

Status RenderAnimation(const std::vector<AnimationPanel>& panels, const AnimationOptions& options,
                       const std::string& gif_path) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("AnimationOptions: " + error);
  if (panels.empty()) return Status::Error("animation: no panels");
  std::vector<JointPositions> joints(panels.size());
  std::vector<Eigen::Vector2d> travel(panels.size());
  int longest = 0;
  double top = 0.0;
  double rate = 0.0;
  for (size_t i = 0; i < panels.size(); ++i) {
    if (panels[i].skeleton == nullptr || panels[i].motion == nullptr) {
      return Status::Error("animation: panel " + std::to_string(i) + " has no skeleton or motion");
    }
    SLDS_RETURN_IF_ERROR(ComputeJointPositions(*panels[i].skeleton, *panels[i].motion, &joints[i]));
    const int n = joints[i].num_frames();
    if (n < 1) return Status::Error("animation: panel " + std::to_string(i) + " has no frames");
    longest = std::max(longest, n);
    rate = std::max(rate, panels[i].motion->sample_rate_hz);
    const Eigen::Matrix3Xd& root = joints[i].positions[0];
    Eigen::Vector2d d(root(0, n - 1) - root(0, 0), root(2, n - 1) - root(2, 0));
    if (d.norm() < 1e-6) d = Eigen::Vector2d(1.0, 0.0);
    travel[i] = d.normalized();
    for (const Eigen::Matrix3Xd& p : joints[i].positions) {
      const Eigen::Vector3d& floor = panels[i].floor;
      for (int t = 0; t < n; ++t) {
        top = std::max(top, p(1, t) - (floor[0] + floor[1] * p(0, t) + floor[2] * p(2, t)));
      }
    }
  }
  const int frames = std::min(options.max_frames, (longest + options.frame_step - 1) / options.frame_step);
  const int delay = options.delay_centiseconds > 0
                        ? options.delay_centiseconds
                        : std::max(1, static_cast<int>(std::lround(100.0 * options.frame_step /
                                                                   (rate > 0 ? rate : 120.0))));
  const double half_width = 1.0;  // metres either side of the root
  std::string script = "set size ratio -1\nunset key\nunset ytics\nunset xtics\nunset border\n";
  script += "set yrange [-0.1:" + Number(top + 0.15) + "]\nset xrange [" + Number(-half_width) + ":" +
            Number(half_width) + "]\n";
  const int columns = static_cast<int>(panels.size());
  for (int k = 0; k < frames; ++k) {
    script += "set multiplot layout 1," + std::to_string(columns);
    if (!options.title.empty()) script += " title " + GnuplotQuote(options.title);
    script += "\n";
    for (size_t i = 0; i < panels.size(); ++i) {
      const int n = joints[i].num_frames();
      const int t = std::min(n - 1, k * options.frame_step);
      const Eigen::Matrix3Xd& root = joints[i].positions[0];
      const Eigen::Vector3d& floor = panels[i].floor;
      const double ground = floor[0] + floor[1] * root(0, t) + floor[2] * root(2, t);
      auto u = [&](const Eigen::Vector3d& p) {
        return travel[i].dot(Eigen::Vector2d(p[0] - root(0, t), p[2] - root(2, t)));
      };
      std::string blocks[3];
      const Skeleton& skeleton = *panels[i].skeleton;
      for (int b = 1; b < skeleton.num_bones(); ++b) {
        const Eigen::Vector3d a = joints[i].positions[skeleton.bones[b].parent].col(t);
        const Eigen::Vector3d e = joints[i].positions[b].col(t);
        blocks[LimbOf(skeleton.bones[b].name)] += Number(u(a)) + " " + Number(a[1] - ground) + "\n" +
                                                  Number(u(e)) + " " + Number(e[1] - ground) + "\n\n";
      }
      script += "set title " + GnuplotQuote(panels[i].title + "  frame " + std::to_string(t)) + "\n";
      script += "unset arrow\nset arrow from " + Number(-half_width) + ",0 to " + Number(half_width) +
                ",0 nohead lc rgb 'gray50'\n";
      script += "plot '-' with lines lw 3 lc rgb 'black', '-' with lines lw 3 lc rgb '#1f5fbf', "
                "'-' with lines lw 3 lc rgb '#d62728'\n";
      for (const int block : {2, 0, 1}) {
        script += blocks[block].empty() ? "0 0\n" : blocks[block];
        script += "e\n";
      }
    }
    script += "unset multiplot\n";
  }
  PlotOptions plot;
  plot.width = options.panel_width * columns;
  plot.height = options.height;
  plot.keep_script = false;
  return RenderGnuplotGif(script, gif_path, delay, plot);
}

bool FootPlotOptions::IsValid(std::string* error) const {
  if (left_ball_bone.empty() || right_ball_bone.empty()) {
    return InvalidOption(error, "ball bones must be named");
  }
  if (width < 100 || height < 100 || width > 8000 || height > 8000) {
    return InvalidOption(error, "width and height must be in [100, 8000]");
  }
  return floor.allFinite() ? true : (*error = "floor must be finite", false);
}

Status RenderFootPlot(const Skeleton& skeleton, const Motion& motion,
                      const Eigen::Matrix<bool, 2, Eigen::Dynamic>& stance,
                      const FootPlotOptions& options, const std::string& png_path) {
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(PoseForFigure(skeleton, motion, options, "FootPlotOptions", 3,
                                     "foot plot: expected at least 3 frames", &joints));
  const int n = joints.num_frames();
  if (stance.cols() != 0 && stance.cols() != n) {
    return Status::Error("foot plot: the stance mask has " + std::to_string(stance.cols()) +
                         " frames, the motion " + std::to_string(n));
  }
  const double rate = motion.sample_rate_hz;
  std::vector<Eigen::VectorXd> columns = {Eigen::VectorXd::LinSpaced(n, 0.0, (n - 1) / rate)};
  const std::string* balls[2] = {&options.left_ball_bone, &options.right_ball_bone};
  for (int f = 0; f < 2; ++f) {
    const int b = skeleton.BoneIndex(*balls[f]);
    if (b < 0) return Status::Error("foot plot: the skeleton has no bone '" + *balls[f] + "'");
    const Eigen::Matrix3Xd& p = joints.positions[b];
    Eigen::VectorXd height(n), speed(n);
    for (int t = 0; t < n; ++t) {
      height[t] = p(1, t) - (options.floor[0] + options.floor[1] * p(0, t) + options.floor[2] * p(2, t));
      const int a = std::max(0, t - 1), c = std::min(n - 1, t + 1);
      speed[t] = Eigen::Vector2d(p(0, c) - p(0, a), p(2, c) - p(2, a)).norm() * rate / (c - a);
    }
    columns.push_back(height);
    columns.push_back(speed);
  }
  std::string script = GnuplotDataBlock("feet", columns);
  std::string shading;
  int object = 1;
  for (int f = 0; f < static_cast<int>(stance.rows()) && stance.cols() == n; ++f) {
    const std::string color = f == 0 ? "'#1f5fbf'" : "'#d62728'";
    for (int t = 0; t < n;) {
      if (!stance(f, t)) {
        ++t;
        continue;
      }
      int e = t;
      while (e < n && stance(f, e)) ++e;
      // Left stance in the lower half of each panel, right in the upper half.
      shading += "set object " + std::to_string(object++) + " rect from " + Number(t / rate) +
                 ", graph " + (f == 0 ? "0" : "0.5") + " to " + Number((e - 1) / rate) +
                 ", graph " + (f == 0 ? "0.5" : "1") + " fc rgb " + color +
                 " fs transparent solid 0.15 noborder behind\n";
      t = e;
    }
  }
  script += "set multiplot layout 2,1 title " + GnuplotQuote(options.title) + "\n";
  script += shading + "set grid\nset key outside right\nset ylabel 'ball height (m)'\n";
  script += "set xrange [0:" + Number((n - 1) / rate) + "]\n";
  script += "plot $feet using 1:2 with lines lw 2 lc rgb '#1f5fbf' title 'left', "
            "$feet using 1:4 with lines lw 2 lc rgb '#d62728' title 'right'\n";
  script += "set xlabel 'time (s), stance shaded (left lower, right upper half)'\n";
  script += "set ylabel 'horizontal speed (m/s)'\n";
  script += "plot $feet using 1:3 with lines lw 2 lc rgb '#1f5fbf' title 'left', "
            "$feet using 1:5 with lines lw 2 lc rgb '#d62728' title 'right'\nunset multiplot\n";
  return RenderPng(script, png_path, options.width, options.height);
}

Status RenderChannelPlot(const Sequence& sequence, const ContactReference& reference,
                         const ChannelPlotOptions& options, const std::string& png_path) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("ChannelPlotOptions: " + error);
  Sequence chosen;
  SLDS_RETURN_IF_ERROR(sequence.SelectChannels(options.channels, &chosen).WithContext("plot"));
  if (chosen.num_frames() < 2) return Status::Error("plot: expected at least 2 frames");
  const double dt = 1.0 / chosen.sample_rate_hz;
  std::vector<Eigen::VectorXd> columns;
  columns.push_back(Eigen::VectorXd::LinSpaced(chosen.num_frames(), 0.0,
                                               (chosen.num_frames() - 1) * dt));
  for (int c = 0; c < chosen.num_channels(); ++c) {
    columns.push_back(chosen.samples.row(c).transpose());
  }
  std::string script = GnuplotDataBlock("channels", columns);
  const double lo = chosen.samples.minCoeff(), hi = chosen.samples.maxCoeff();
  const double range = std::max(hi - lo, 1e-6);
  const double bar_left = lo - 0.06 * range, bar_right = lo - 0.12 * range;
  if (!options.title.empty()) script += "set title " + GnuplotQuote(options.title) + "\n";
  script += "set xlabel 'time (s)'\nset key outside right\nset grid\n";
  script += "set xrange [0:" + Number((chosen.num_frames() - 1) * dt) + "]\n";
  script += "set yrange [" + Number(lo - 0.18 * range) + ":" + Number(hi + 0.05 * range) + "]\n";
  int object = 1;
  for (const ContactEvent& e : reference.events) {
    const std::string color = e.side == Side::kLeft ? "'#1f5fbf'" : "'#d62728'";
    const std::string style = e.kind == ContactKind::kHeelStrike ? "dt 1" : "dt 2";
    script += "set arrow " + std::to_string(object++) + " from " + Number(e.frame * dt) +
              ", graph 0 to " + Number(e.frame * dt) + ", graph 1 nohead lc rgb " + color +
              " " + style + "\n";
  }
  for (const ContactInterval& c : reference.contacts) {
    const double y = c.side == Side::kLeft ? bar_left : bar_right;
    const std::string color = c.side == Side::kLeft ? "'#1f5fbf'" : "'#d62728'";
    script += "set arrow " + std::to_string(object++) + " from " + Number(c.begin * dt) + "," +
              Number(y) + " to " + Number((c.end - 1) * dt) + "," + Number(y) +
              " nohead lw 6 lc rgb " + color + "\n";
  }
  script += "plot ";
  for (int c = 0; c < chosen.num_channels(); ++c) {
    if (c > 0) script += ", ";
    script += "$channels using 1:" + std::to_string(c + 2) + " with lines lw 2 title " +
              GnuplotQuote(chosen.channel_names[c]);
  }
  // Legend entries for the markers.
  script += ", NaN with lines lc rgb '#1f5fbf' title 'left strike (solid) / toe-off (dashed)'"
            ", NaN with lines lc rgb '#d62728' title 'right strike / toe-off'\n";
  return RenderPng(script, png_path, options.width, options.height);
}

}  // namespace slds
