#include "experiments/common/ablation_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "slds/base/gnuplot.h"
#include "slds/base/string_printf.h"
#include "slds/gait/paired_bootstrap.h"

namespace slds {
namespace {

std::string Fixed(double value, int precision) {
  if (!std::isfinite(value)) return "-";
  return StringPrintf("%.*f", precision, value);
}

// The scored horizon nearest k.
int Nearest(const std::vector<int>& horizons, int k) {
  int best = horizons.front();
  for (int h : horizons) {
    if (std::abs(h - k) < std::abs(best - k)) best = h;
  }
  return best;
}

}  // namespace

void AddAblationIntervals(const GaitModel& model, const GaitClip& clip, const ClipPredictions& predictions,
                          const std::vector<int>& horizons, int first_frame, const std::string& gait,
                          IntervalScores* scores) {
  const IntervalCalibration& calibration = model.interval_calibration;
  for (size_t h = 0; h < horizons.size(); ++h) {
    const int k = horizons[h];
    const Eigen::MatrixXd& s = predictions.at("switching")[h];
    const Eigen::MatrixXd& s_sd = predictions.at("switching_sd")[h];
    const bool calibrated = !calibration.empty() && calibration.predictor == "switching";
    scores->Add(gait + "|switching", k, s, s_sd, clip.angles, first_frame,
                calibrated ? calibration.HalfWidths(k) : std::vector<double>());
    scores->Add(gait + "|switching_gaussian", k, s, s_sd, clip.angles, first_frame);
    scores->Add(gait + "|linear", k, predictions.at("linear")[h], predictions.at("linear_sd")[h], clip.angles,
                first_frame);
  }
}

nlohmann::json HeldOutErrorTrace(const GaitClip& clip, const ClipPredictions& predictions,
                                 const std::vector<int>& horizons, const std::string& gait, int first_frame) {
  const std::string comparison = predictions.count("full_var") ? "full_var" : "var";
  std::vector<int> shown = {Nearest(horizons, 10), Nearest(horizons, 40)};
  shown.erase(std::unique(shown.begin(), shown.end()), shown.end());
  nlohmann::json trace = {{"gait", gait}, {"clip", clip.name()}, {"horizons", shown},
                          {"comparison", comparison}, {"reference_heel_strikes", ReferenceHeelStrikes(clip)}};
  const double channels = static_cast<double>(clip.angles.rows());
  for (const std::string name : {std::string("switching"), comparison}) {
    nlohmann::json per_horizon = nlohmann::json::array();
    nlohmann::json starts = nlohmann::json::array();
    for (int k : shown) {
      const size_t h = std::find(horizons.begin(), horizons.end(), k) - horizons.begin();
      const Eigen::MatrixXd& p = predictions.at(name)[h];
      const Eigen::MatrixXd& other = predictions.at(name == "switching" ? comparison : "switching")[h];
      std::vector<double> e;
      std::vector<int> t_list;
      for (int t = std::max(0, first_frame); t + k < clip.num_frames(); ++t) {
        if (!p.col(t).allFinite() || !other.col(t).allFinite()) continue;
        e.push_back(std::sqrt((clip.angles.col(t + k) - p.col(t)).squaredNorm() / channels));
        t_list.push_back(t);
      }
      per_horizon.push_back(e);
      starts.push_back(t_list);
    }
    trace[name] = per_horizon;
    trace["start"] = starts;
  }
  return trace;
}

void WriteIntervalTable(const IntervalScores& scores, const std::string& gait, std::ostringstream* md) {
  const std::vector<std::string> names = {"switching", "switching_gaussian", "linear"};
  const std::vector<int> horizons = scores.Horizons();
  if (horizons.empty() || std::isnan(scores.Coverage(gait + "|switching", horizons.front(), 0.5))) return;
  *md << "### Predictive intervals on the held-out clips (default variant)\n\nShare of held-out (frame, "
         "angle) truths inside the central 50 % / 95 % intervals (targets 0.45-0.55 / 0.92-0.97). "
         "switching: prediction +- q(k) sd with the half-widths calibrated on held-out folds of the "
         "training clips (gait/interval_calibration.h); switching_gaussian: the same predictions and sd "
         "with the Gaussian z; linear: Gaussian.\n\n| intervals | level |";
  for (int k : horizons) *md << " k=" << k << " |";
  *md << "\n|---|---|";
  for (size_t h = 0; h < horizons.size(); ++h) *md << "---|";
  *md << "\n";
  for (const std::string& name : names) {
    for (double level : {0.5, 0.95}) {
      *md << "| " << name << " | " << static_cast<int>(std::lround(100 * level)) << " % |";
      for (int k : horizons) *md << " " << Fixed(scores.Coverage(gait + "|" + name, k, level), 3) << " |";
      *md << "\n";
    }
  }
  *md << "\n";
}

Status WriteHeldOutFigure5(const nlohmann::json& traces, const std::string& gait, const std::string& directory,
                           std::ostringstream* md) {
  const nlohmann::json* trace = nullptr;
  for (const nlohmann::json& t : traces) {
    if (t["gait"] == gait) {
      trace = &t;
      break;
    }
  }
  if (trace == nullptr) return Status::Ok();
  const std::vector<int> shown = (*trace)["horizons"];
  const std::string comparison = (*trace)["comparison"];
  const std::string clip = (*trace)["clip"];
  std::ostringstream fig;
  fig << "set multiplot layout " << shown.size() << ",1 title "
      << GnuplotQuote("Figure 5 on a held-out clip (" + gait + ", " + clip + "): k-step errors") << "\n";
  int last = 0;
  for (const nlohmann::json& start : (*trace)["start"]) {
    if (!start.empty()) last = std::max(last, start.back().get<int>() + shown.back());
  }
  fig << "set xrange [0:" << last + 1 << "]\n";
  const std::vector<int> strikes = (*trace)["reference_heel_strikes"];
  for (int h : strikes) fig << "set arrow from " << h << ", graph 0 to " << h << ", graph 1 nohead lc rgb '#bbbbbb'\n";
  for (size_t h = 0; h < shown.size(); ++h) {
    const std::vector<int> start = (*trace)["start"][h];
    const std::vector<double> s = (*trace)["switching"][h], c = (*trace)[comparison][h];
    Eigen::VectorXd frame(start.size()), sv(start.size()), cv(start.size());
    for (size_t i = 0; i < start.size(); ++i) {
      frame(i) = start[i] + shown[h];  // plotted at the predicted frame, where the contacts are
      sv(i) = s[i];
      cv(i) = c[i];
    }
    const std::string block = "e" + std::to_string(h);
    fig << GnuplotDataBlock(block, {frame, sv, cv}) << "set title " << GnuplotQuote(std::to_string(shown[h]) + " frames ahead")
        << "\nset xlabel 'predicted frame (grey: reference heel strikes)'\nset ylabel 'error (degrees per angle)'\nset grid\n"
        << "plot $" << block << " using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'switching (default)', $" << block
        << " using 1:3 with lines lw 2 dt 2 lc rgb '#d62728' title " << GnuplotQuote(comparison) << "\n";
  }
  fig << "unset multiplot\n";
  PlotOptions options;
  options.height = 350 * static_cast<int>(shown.size());
  SLDS_RETURN_IF_ERROR(RenderGnuplotPng(fig.str(), directory + "/figure5_held_out_" + gait + ".png", options));
  *md << "Figure 5 on a held-out clip: the default switching model's and the " << comparison
      << " predictor's k-step error per frame on " << clip << " (learned without it).\n\n![Figure 5, held out](figure5_held_out_"
      << gait << ".png)\n\n";
  return Status::Ok();
}

Status WriteHorizonBandFigure(const PredictionErrors& errors, const std::string& lead, const std::string& gait,
                              const std::vector<int>& horizons, const nlohmann::json& clips,
                              const std::string& directory, std::ostringstream* md, nlohmann::json* bands) {
  std::vector<std::string> names, subjects;
  for (const nlohmann::json& clip : clips) {
    if (clip["gait"] != gait) continue;
    names.push_back(clip["clip"].get<std::string>());
    subjects.push_back(ClipSubject(names.back()));
  }
  const std::vector<std::string> predictors = {"switching", "linear", "var", "full_var", "phase_template",
                                               "previous_stride", "zero_velocity"};
  const std::string prefix = lead + "|" + gait + "|";
  std::ostringstream plot;
  std::vector<std::string> drawn;
  int block = 0;
  for (const std::string& p : predictors) {
    std::vector<double> ks, rms, lo, hi;
    for (int k : horizons) {
      std::vector<PairedUnit> units;
      for (size_t i = 0; i < names.size(); ++i) {
        const std::string name = prefix + p + "|" + names[i];
        const PredictionErrors::Sums* sums = errors.Find(name, k);
        if (sums == nullptr || !(sums->count > 0.0)) continue;
        units.push_back({sums->squared_error, 0.0, sums->count, subjects[i]});
      }
      if (units.size() < 2) continue;
      BootstrapInterval ci;
      SLDS_RETURN_IF_ERROR(PairedBootstrapRmsDifference(units, PairedBootstrapOptions(), &ci));
      ks.push_back(k);
      rms.push_back(ci.estimate);
      lo.push_back(ci.lo);
      hi.push_back(ci.hi);
      bands->push_back({{"gait", gait}, {"predictor", p}, {"frames", k}, {"rms", ci.estimate}, {"ci", {ci.lo, ci.hi}}});
    }
    if (ks.empty()) continue;
    std::vector<Eigen::VectorXd> columns;
    for (const std::vector<double>* v : {&ks, &rms, &lo, &hi}) {
      columns.push_back(Eigen::Map<const Eigen::VectorXd>(v->data(), v->size()));
    }
    plot << GnuplotDataBlock("b" + std::to_string(block++), columns);
    drawn.push_back(p);
  }
  if (drawn.empty()) return Status::Ok();
  plot << "set title " << GnuplotQuote("Held-out " + gait + "s: RMS error with 95 % bootstrap bands (" + lead + ")")
       << "\nset xlabel 'horizon k (frames at 120 Hz)'\nset ylabel 'RMS error (degrees, 56 angles)'\n"
       << "set logscale x\nset xrange [" << 0.9 * horizons.front() << ":" << 1.1 * horizons.back()
       << "]\nset key outside right\nset grid\nset style fill transparent solid 0.2 noborder\nplot ";
  for (size_t i = 0; i < drawn.size(); ++i) {
    const std::string b = "$b" + std::to_string(i);
    plot << (i ? ", " : "") << b << " using 1:3:4 with filledcurves lc " << i + 1 << " notitle, " << b
         << " using 1:2 with linespoints lw 2 lc " << i + 1 << " title " << GnuplotQuote(drawn[i]);
  }
  plot << "\n";
  SLDS_RETURN_IF_ERROR(RenderGnuplotPng(plot.str(), directory + "/ablation_bands_" + gait + ".png"));
  *md << "Every predictor's held-out RMS with its 95 % bootstrap interval over the clips (clips drawn "
         "within subjects drawn when there are several):\n\n![bands](ablation_bands_"
      << gait << ".png)\n\n";
  return Status::Ok();
}

}  // namespace slds
