// The Python module `slds` (pybind11): load clips, detect their contacts, learn a gait
// model, score its k-step predictions, synthesize motion, and read and write models, with
// the same library calls, defaults and numbers as the programs of build/bin.
//
//   PYTHONPATH=build/python python3
//   >>> import slds
//   >>> clip = slds.load_clip("data/cmu/35_01.amc")    # 35.asf found beside it
//   >>> clip.angles.shape, clip.fps                     # (T, 56) degrees, 120.0
//   >>> slds.detect_contacts(clip)["heel_strikes"]      # slds_detect's "switches"
//   >>> model = slds.learn([clip, slds.load_clip("data/cmu/35_02.amc")], pca_components=4)
//   >>> model.evaluate(slds.load_clip("data/cmu/35_03.amc"), horizons=[1, 10])["switching"]
//   {1: 0.8704..., 10: 2.7569...}
//   >>> model.synthesize(240, seed=1).write_bvh("walk.bvh")
//   >>> model.save("walk.json"); slds.load_model("walk.json")
//
// Which library call each Python call is (and so which program it agrees with):
//   load_clip        ResolveClipSpecs + LoadGaitClip (gait/gait_data.h), as slds_learn and
//                    slds_evaluate load their --inputs (angle-continuity repair included);
//   detect_contacts  DetectClipEvents with the robust detector (gait/gait_segmentation.h)
//                    on the clip's four leg angles: what slds_detect --input=CLIP reports;
//   learn            LearnGaitModel with GaitLearnOptions (keyword names = field names,
//                    enums by the programs' spellings, e.g. mode_family="state_space";
//                    as in slds_learn, options the mode family never reads are refused);
//   Model.evaluate   CheckGaitModelForUse + EvaluateGaitClip, slds_evaluate's defaults;
//   Model.synthesize CheckGaitModelForUse + SynthesizeGait, slds_synthesize's defaults.
//
// Errors: a failed library Status raises slds.Error (a RuntimeError) with the library's
// one-line message; invalid option values raise ValueError, unknown option names and
// wrong types TypeError. The long calls release the GIL.
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "slds/slds.h"

namespace py = pybind11;

namespace {

// The module's exception type, set when the module is created.
PyObject* g_error_type = nullptr;

// A library error as slds.Error.
[[noreturn]] void ThrowStatus(const slds::Status& status) {
  PyErr_SetString(g_error_type, status.message().c_str());
  throw py::error_already_set();
}

void ThrowIfError(const slds::Status& status) {
  if (!status.ok()) ThrowStatus(status);
}

// nlohmann::json -> Python objects (via the json module: the summaries are small).
py::object ToPython(const nlohmann::json& json) {
  return py::module_::import("json").attr("loads")(json.dump());
}

// A read-only T x m view of a channels x T column-major matrix (the same memory read
// row-major), kept alive by owner.
py::array FramesView(const Eigen::MatrixXd& channels_by_frames, py::handle owner) {
  const py::ssize_t m = channels_by_frames.rows(), t = channels_by_frames.cols();
  py::array_t<double> view({t, m},
                           {static_cast<py::ssize_t>(sizeof(double)) * m,
                            static_cast<py::ssize_t>(sizeof(double))},
                           channels_by_frames.data(), owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(view);
}

// ---- clips -------------------------------------------------------------------------------

struct Clip {
  slds::GaitClip clip;
};

std::shared_ptr<Clip> LoadClip(const std::string& path, const py::object& asf,
                               const py::object& skeleton_map) {
  // The skeleton map (mocap/skeleton_map.h): a JSON file, or None for the built-in map
  // found from the joint names (CMU ASF, CMU BVH, Bandai-Namco).
  const std::string map_path =
      skeleton_map.is_none() ? std::string() : skeleton_map.cast<std::string>();
  // A path names one file: the clip-list syntax of the programs (commas, folders) is theirs.
  if (path.empty()) throw py::value_error("load_clip: path is empty");
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw py::value_error("load_clip: " + path + " is a folder (expected one clip file)");
  }
  const std::string asf_path = asf.is_none() ? std::string() : asf.cast<std::string>();
  auto result = std::make_shared<Clip>();
  {
    py::gil_scoped_release release;
    std::vector<slds::ClipSpec> specs;
    slds::Status status = slds::ResolveClipSpecs(path, asf_path, "", &specs, map_path);
    if (status.ok() && specs.size() != 1) {
      status = slds::Status::Error("load_clip: '" + path + "' names " +
                                   std::to_string(specs.size()) + " clips (expected one file)");
    }
    if (status.ok()) status = slds::LoadGaitClip(specs[0], &result->clip);
    if (!status.ok()) {
      py::gil_scoped_acquire acquire;
      ThrowStatus(status);
    }
  }
  return result;
}

std::vector<int> EventFrames(const std::vector<slds::GaitEvent>& events,
                             std::initializer_list<slds::EventKind> kinds) {
  std::vector<int> frames;
  for (const slds::GaitEvent& event : events) {
    for (slds::EventKind kind : kinds) {
      if (event.kind == kind) frames.push_back(event.frame);
    }
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

py::dict DetectContacts(const Clip& clip) {
  std::vector<slds::GaitEvent> events;
  slds::Status status;
  {
    py::gil_scoped_release release;
    status = slds::DetectClipEvents(clip.clip, slds::SegmentationSource::kRobust, &events);
  }
  ThrowIfError(status);
  py::list listed;
  for (const slds::GaitEvent& event : events) {
    py::dict item;
    item["frame"] = event.frame;
    item["kind"] = slds::EventKindName(event.kind);
    item["side"] = slds::EventSideName(event.side);
    listed.append(std::move(item));
  }
  py::dict result;
  // Data without a gait give unlabelled switches: they are the heel strikes' stand-ins,
  // as in slds_detect's "switches".
  result["heel_strikes"] = EventFrames(events, {slds::EventKind::kHeelStrike,
                                                slds::EventKind::kSwitch});
  result["toe_offs"] = EventFrames(events, {slds::EventKind::kToeOff});
  result["events"] = std::move(listed);
  return result;
}

// ---- options by keyword -------------------------------------------------------------------

// One keyword option: how it is set from a Python value.
template <typename Options>
using Setter = std::function<void(const py::handle&, Options*)>;

template <typename T>
T CastOption(const std::string& name, const py::handle& value) {
  // bool is an int in Python; an int option given True is almost surely a mistake, and a
  // float given to an int option would be truncated silently: both are refused.
  if constexpr (std::is_same_v<T, bool>) {
    if (!py::isinstance<py::bool_>(value)) {
      throw py::type_error(name + ": expected True or False, got " +
                           py::str(value.get_type().attr("__name__")).cast<std::string>());
    }
  } else if constexpr (std::is_integral_v<T>) {
    if (py::isinstance<py::bool_>(value) || !py::isinstance<py::int_>(value)) {
      throw py::type_error(name + ": expected an int, got " +
                           py::str(value.get_type().attr("__name__")).cast<std::string>());
    }
  }
  try {
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error(name + ": cannot convert " +
                         py::str(value.get_type().attr("__name__")).cast<std::string>() +
                         " to the option's type");
  }
}

template <typename Options, typename T>
std::pair<std::string, Setter<Options>> Field(const std::string& name, T Options::*member) {
  return {name, [name, member](const py::handle& value, Options* options) {
            options->*member = CastOption<T>(name, value);
          }};
}

// An enum option given by its program spelling ("state_space").
template <typename Options, typename E>
std::pair<std::string, Setter<Options>> EnumField(const std::string& name, E Options::*member,
                                                  bool (*parse)(const std::string&, E*),
                                                  const std::string& expected) {
  return {name, [=](const py::handle& value, Options* options) {
            const std::string text = CastOption<std::string>(name, value);
            if (!parse(text, &(options->*member))) {
              throw py::value_error(name + ": expected " + expected + ", got '" + text + "'");
            }
          }};
}

template <typename Options>
void ApplyOptions(const char* function, const std::map<std::string, Setter<Options>>& setters,
                  const py::kwargs& kwargs, Options* options) {
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    const auto it = setters.find(name);
    if (it == setters.end()) {
      std::string known;
      for (const auto& entry : setters) known += (known.empty() ? "" : ", ") + entry.first;
      throw py::type_error(std::string(function) + "() got an unknown option '" + name +
                           "' (known: " + known + ")");
    }
    it->second(value, options);
  }
  std::string error;
  if (!options->IsValid(&error)) throw py::value_error(std::string(function) + "(): " + error);
}

const std::map<std::string, Setter<slds::GaitLearnOptions>>& LearnSetters() {
  using O = slds::GaitLearnOptions;
  static const auto* setters = new std::map<std::string, Setter<O>>{
      EnumField<O>("segmentation", &O::segmentation, &slds::ParseSegmentationSource,
                   "robust, paper, hip_extremum or reference"),
      EnumField<O>("mode_family", &O::mode_family, &slds::ParseModeFamily,
                   "var or state_space"),
      EnumField<O>("mode_start", &O::mode_start, &slds::ParseModeStart,
                   "from_linear or subspace_per_mode"),
      EnumField<O>("jacobian", &O::jacobian, &slds::ParseJacobianMethod,
                   "autodiff, analytic or compressed"),
      Field("tie_weight", &O::tie_weight),
      Field("tie_weight_grid", &O::tie_weight_grid),
      Field("cv_horizons", &O::cv_horizons),
      Field("enforce_stability", &O::enforce_stability),
      Field("max_cycle_radius", &O::max_cycle_radius),
      Field("num_modes", &O::num_modes),
      Field("pca_components", &O::pca_components),
      Field("state_dim", &O::state_dim),
      Field("block_rows", &O::block_rows),
      Field("refine", &O::refine),
      Field("refine_switch_times", &O::refine_switch_times),
      Field("switch_window", &O::switch_window),
      Field("max_iterations", &O::max_iterations),
      Field("switching_max_iterations", &O::switching_max_iterations),
      Field("num_threads", &O::num_threads),
      Field("var_order", &O::var_order),
      Field("reset_maps", &O::reset_maps),
      Field("switch_latency", &O::switch_latency),
      Field("log_progress", &O::log_progress),
  };
  return *setters;
}

const std::map<std::string, Setter<slds::GaitEvaluateOptions>>& EvaluateSetters() {
  using O = slds::GaitEvaluateOptions;
  static const auto* setters = new std::map<std::string, Setter<O>>{
      EnumField<O>("residual_carry", &O::residual_carry, &slds::ParseResidualCarry,
                   "none, last, window_mean or adaptive"),
      Field("near_radius", &O::near_radius),
      Field("first_frame", &O::first_frame),
      Field("min_stride_seconds", &O::min_stride_seconds),
      Field("max_stride_seconds", &O::max_stride_seconds),
      Field("predict_switches", &O::predict_switches),
      Field("online_contacts", &O::online_contacts),
      Field("residual_window_seconds", &O::residual_window_seconds),
      Field("subspace_offset_cycles", &O::subspace_offset_cycles),
  };
  return *setters;
}

const std::map<std::string, Setter<slds::GaitSynthesisOptions>>& SynthesisSetters() {
  using O = slds::GaitSynthesisOptions;
  static const auto* setters = new std::map<std::string, Setter<O>>{
      Field("first_mode", &O::first_mode),
      Field("add_innovations", &O::add_innovations),
      Field("compare_training", &O::compare_training),
      Field("compare_linear", &O::compare_linear),
      Field("regress_root", &O::regress_root),
      Field("plant_feet", &O::plant_feet),
      Field("compare_all_training", &O::compare_all_training),
  };
  return *setters;
}

// ---- models -------------------------------------------------------------------------------

struct Motion {
  slds::GaitSynthesisResult result;
  nlohmann::json summary;
};

struct Model {
  slds::GaitModel model;
  // Where relative training paths are resolved for synthesis: the model file's folder
  // (load_model), or the working directory (a model learned here, paths as given).
  std::string directory = ".";
  nlohmann::json learn_summary;  // null for a loaded model
};

std::vector<const Clip*> ClipList(const py::handle& clips) {
  std::vector<const Clip*> list;
  if (py::isinstance<Clip>(clips)) {
    list.push_back(&clips.cast<const Clip&>());
    return list;
  }
  if (!py::isinstance<py::iterable>(clips) || py::isinstance<py::str>(clips)) {
    throw py::type_error("learn(): clips: expected a Clip or a list of Clips");
  }
  for (const py::handle item : clips) {
    if (!py::isinstance<Clip>(item)) {
      throw py::type_error("learn(): clips: expected Clips (from slds.load_clip), got " +
                           py::str(item.get_type().attr("__name__")).cast<std::string>());
    }
    list.push_back(&item.cast<const Clip&>());
  }
  if (list.empty()) throw py::value_error("learn(): clips: no clips given");
  return list;
}

std::shared_ptr<Model> Learn(const py::object& clips, const py::kwargs& kwargs) {
  const std::vector<const Clip*> list = ClipList(clips);
  slds::GaitLearnOptions options;
  ApplyOptions("learn", LearnSetters(), kwargs, &options);
  // As slds_learn: an option the chosen mode family never reads is refused, not ignored.
  const bool var_modes = options.mode_family == slds::ModeFamily::kAutoregressive;
  for (const char* name :
       {"mode_start", "refine_switch_times", "switch_window", "switching_max_iterations"}) {
    if (var_modes && kwargs.contains(name)) {
      throw py::value_error(std::string("learn(): ") + name +
                            " has no effect with mode_family='var' (closed-form VAR modes, no "
                            "joint Ceres problem); pass mode_family='state_space' to use it");
    }
  }
  if (!var_modes && kwargs.contains("tie_weight")) {
    throw py::value_error("learn(): tie_weight has no effect with mode_family='state_space' (it "
                          "ties VAR modes)");
  }
  auto model = std::make_shared<Model>();
  slds::Status status;
  {
    py::gil_scoped_release release;
    std::vector<slds::GaitClip> training;
    training.reserve(list.size());
    for (const Clip* clip : list) training.push_back(clip->clip);
    slds::GaitLearnSummary summary;
    status = slds::LearnGaitModel(training, options, &model->model, &summary);
    if (status.ok()) model->learn_summary = summary.ToJson();
  }
  ThrowIfError(status);
  return model;
}

py::dict Evaluate(const Model& model, const Clip& clip, const std::vector<int>& horizons,
                  bool near_switches, bool allow_unstable, const py::kwargs& kwargs) {
  slds::GaitEvaluateOptions options;
  options.horizons = horizons;
  ApplyOptions("evaluate", EvaluateSetters(), kwargs, &options);
  slds::PredictionErrors errors;
  slds::Status status;
  {
    py::gil_scoped_release release;
    status = slds::CheckGaitModelForUse(model.model, allow_unstable);
    if (status.ok()) {
      status = slds::EvaluateGaitClip(model.model, clip.clip, options, &errors, nullptr);
    }
  }
  ThrowIfError(status);
  // As slds_evaluate's tables: a predictor without an error at a horizon (the clip too
  // short for it) is left out of that horizon.
  py::dict result;
  for (const std::string& predictor : errors.Predictors()) {
    py::dict by_horizon;
    for (int k : errors.Horizons()) {
      const double rms = errors.Rms(predictor, k, near_switches);
      if (!std::isnan(rms)) by_horizon[py::int_(k)] = rms;
    }
    result[py::str(predictor)] = std::move(by_horizon);
  }
  return result;
}

std::shared_ptr<Motion> Synthesize(const Model& model, int frames, uint64_t seed,
                                   bool allow_unstable, const py::kwargs& kwargs) {
  slds::GaitSynthesisOptions options;
  options.frames = frames;
  options.seed = seed;
  ApplyOptions("synthesize", SynthesisSetters(), kwargs, &options);
  auto motion = std::make_shared<Motion>();
  slds::Status status;
  {
    py::gil_scoped_release release;
    status = slds::CheckGaitModelForUse(model.model, allow_unstable);
    if (status.ok()) status = slds::SynthesizeGait(model.model, model.directory, options,
                                                   &motion->result);
    if (status.ok()) motion->summary = slds::GaitSynthesisJson(options, motion->result);
  }
  ThrowIfError(status);
  return motion;
}

std::shared_ptr<Model> LoadModel(const std::string& path) {
  auto model = std::make_shared<Model>();
  slds::Status status;
  {
    py::gil_scoped_release release;
    status = slds::ReadGaitModel(path, &model->model);
  }
  ThrowIfError(status);
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  model->directory = parent.empty() ? "." : parent.string();
  return model;
}

}  // namespace

PYBIND11_MODULE(slds, m) {
  m.doc() = "Switching linear dynamical systems of human gait (switches at ground contacts).";
  // glog is not initialized here: slds logs only on request (log_progress) and Ceres
  // rarely, to stderr either way, while another extension of the same process may
  // initialize glog itself (a second InitGoogleLogging aborts).
  m.attr("__version__") = slds::kVersion;

  // Kept for the life of the process (a static would release it after the interpreter).
  auto* error = new py::exception<std::runtime_error>(m, "Error", PyExc_RuntimeError);
  g_error_type = error->ptr();
  error->doc() = "A failed library call; the message is the library's one-line Status.";

  py::class_<Clip, std::shared_ptr<Clip>>(m, "Clip",
                                          "A gait clip: joint angles (degrees) of one trial.")
      .def_property_readonly("name", [](const Clip& c) { return c.clip.name(); },
                             "File stem, e.g. '35_01'.")
      .def_property_readonly("path", [](const Clip& c) { return c.clip.spec.amc_path; })
      .def_property_readonly("skeleton_path", [](const Clip& c) { return c.clip.spec.asf_path; })
      .def_property_readonly("fps", [](const Clip& c) { return c.clip.sample_rate_hz; },
                             "Frames per second.")
      .def_property_readonly("num_frames", [](const Clip& c) { return c.clip.num_frames(); })
      .def_property_readonly("channel_names", [](const Clip& c) { return c.clip.angle_names; },
                             "The m modelled channels ('bone.dof', root excluded).")
      .def_property_readonly(
          "angles",
          [](py::object self) { return FramesView(self.cast<const Clip&>().clip.angles, self); },
          "T x m read-only ndarray of joint angles in degrees (after the continuity repair).")
      .def_property_readonly(
          "reference_heel_strikes",
          [](const Clip& c) { return slds::ReferenceHeelStrikes(c.clip); },
          "Heel strikes of the kinematic contact reference (for scoring only).")
      .def("__repr__", [](const Clip& c) {
        return "<slds.Clip " + c.clip.name() + ": " + std::to_string(c.clip.num_frames()) +
               " frames x " + std::to_string(c.clip.angles.rows()) + " channels at " +
               py::str(py::float_(c.clip.sample_rate_hz)).cast<std::string>() + " fps>";
      });

  py::class_<Motion, std::shared_ptr<Motion>>(m, "Motion",
                                              "A synthesized motion on the training skeleton.")
      .def_property_readonly("num_frames",
                             [](const Motion& s) { return s.result.motion.num_frames(); })
      .def_property_readonly("fps", [](const Motion& s) { return s.result.motion.sample_rate_hz; })
      .def_property_readonly("channel_names",
                             [](const Motion& s) { return s.result.motion.channel_names; })
      .def_property_readonly(
          "values",
          [](py::object self) { return FramesView(self.cast<const Motion&>().result.motion.values, self); },
          "T x C read-only ndarray of every skeleton channel (root included).")
      .def_property_readonly("switches", [](const Motion& s) { return s.result.switches; },
                             "First frame of every new segment.")
      .def_property_readonly("modes", [](const Motion& s) { return s.result.modes; })
      .def_property_readonly("summary", [](const Motion& s) { return ToPython(s.summary); },
                             "slds_synthesize's summary of this synthesis (realism, ...).")
      .def(
          "write_bvh",
          [](const Motion& s, const std::string& path) {
            ThrowIfError(slds::WriteBvh(path, s.result.skeleton, s.result.motion));
          },
          py::arg("path"), "Writes the motion as BVH (metres).")
      .def(
          "write_amc",
          [](const Motion& s, const std::string& path) {
            ThrowIfError(slds::WriteAmc(path, s.result.skeleton, s.result.motion));
          },
          py::arg("path"), "Writes the motion as AMC on the training ASF skeleton.");

  py::class_<Model, std::shared_ptr<Model>>(m, "Model", "A learned gait model.")
      .def_property_readonly("channel_names", [](const Model& g) { return g.model.channels; })
      .def_property_readonly("fps", [](const Model& g) { return g.model.sample_rate_hz; })
      .def_property_readonly("pca_components", [](const Model& g) { return g.model.components(); })
      .def_property_readonly("num_modes",
                             [](const Model& g) { return g.model.switching.modes.size(); })
      .def_property_readonly("mode_family", [](const Model& g) { return g.model.mode_family; })
      .def_property_readonly("mode_events", [](const Model& g) { return g.model.mode_events; })
      .def_property_readonly("training_clips", [](const Model& g) { return g.model.training_amc; })
      .def_property_readonly(
          "learn_summary", [](const Model& g) { return ToPython(g.learn_summary); },
          "slds_learn's summary of the learning (None for a loaded model).")
      .def("evaluate", &Evaluate, py::arg("clip"),
           py::arg("horizons") = std::vector<int>(slds::GaitEvaluateOptions().horizons),
           py::arg("near_switches") = false, py::arg("allow_unstable") = false,
           "RMS degrees of the k-step predictions on clip: {predictor: {k: rms}}, the "
           "numbers slds_evaluate reports; near_switches: only frames within near_radius "
           "of the reference heel strikes. Keywords: GaitEvaluateOptions fields.")
      .def("synthesize", &Synthesize, py::arg("frames") = 600, py::arg("seed") = 1,
           py::arg("allow_unstable") = false,
           "A motion of `frames` frames (same seed, same motion). Keywords: "
           "GaitSynthesisOptions fields.")
      .def(
          "save",
          [](const Model& g, const std::string& path) {
            ThrowIfError(slds::WriteGaitModel(g.model, path));
          },
          py::arg("path"), "Writes the model JSON (what slds_learn --model_out writes).");

  m.def("load_clip", &LoadClip, py::arg("path"), py::kw_only(), py::arg("asf") = py::none(),
        py::arg("skeleton_map") = py::none(),
        "Reads one clip: an .amc trial with its ASF (asf=None: SUBJECT.asf beside it) or a "
        ".bvh file; skeleton_map: a JSON skeleton map (None: built-in, by joint names).");
  m.def("detect_contacts", &DetectContacts, py::arg("clip"),
        "Contacts by the robust detector: {'heel_strikes': [...], 'toe_offs': [...], "
        "'events': [{'frame', 'kind', 'side'}, ...]}; heel_strikes are slds_detect's "
        "'switches'.");
  m.def("learn", &Learn, py::arg("clips"),
        "Learns a gait model from clips; keywords are GaitLearnOptions fields "
        "(pca_components=8, state_dim=12, num_modes=2, mode_family='var', ...).");
  m.def("load_model", &LoadModel, py::arg("path"), "Reads a model JSON (slds_learn's).");
}
