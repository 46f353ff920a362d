// The `skinning` Python module: a host like the CLI (app/cli/main.cpp). It loads
// the plugins found at run time into one PluginManager and drives
// skinning::Session. docs/python.md documents the API; app/python/tests the
// contracts.
#include <atomic>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "conversions.h"
#include "evaluation_bindings.h"
#include "host.h"
#include "skinning/bone_posing.h"
#include "skinning/parallel.h"
#include "skinning/workbench.h"

#ifndef SKINNING_VERSION
#define SKINNING_VERSION "unknown"
#endif

namespace skinning::python {
namespace {

namespace fs = std::filesystem;

// A character. `character` is immutable; it is either owned here (load()) or
// part of a Session (Session.character, an aliasing pointer that keeps the
// Session's state alive). Arrays returned from it are read-only views.
struct PyCharacter {
  std::shared_ptr<PluginManager> plugins;  // first member: released last
  std::shared_ptr<const Character> character;
  // The character's workbench: its sessions share the character, the defaults
  // and the handles and weights computed by method.
  std::shared_ptr<Workbench> workbench;
};

// One pipeline. Calls from several Python threads are serialised by `mutex`,
// taken only after the GIL is released (so a thread waiting for it never holds
// the GIL).
struct PySession {
  std::shared_ptr<PluginManager> plugins;  // first member: released last
  std::shared_ptr<Session> session;
  std::mutex mutex;
  std::atomic<std::thread::id> owner{};

  // Runs f(session) with the GIL released and the session locked.
  template <class F>
  auto locked(F&& f) {
    if (owner.load() == std::this_thread::get_id())
      throw Error("this Session is busy in a call on the same thread (e.g. used from its own progress callback)");
    return call(true, [&] {
      std::lock_guard<std::mutex> lock(mutex);
      owner.store(std::this_thread::get_id());
      struct Release {
        std::atomic<std::thread::id>& owner;
        ~Release() { owner.store(std::thread::id{}); }
      } release{owner};
      return f(*session);
    });
  }
};

// Runs step(session, callback) locked and with the GIL released, reporting
// progress to the Python callable `progress` (may be None); whatever the
// callable or a signal raised is rethrown here, with the GIL held again.
template <class Step>
void withProgress(PySession& s, py::object progress, Step&& step) {
  ProgressBridge bridge(std::move(progress));
  try {
    s.locked([&](Session& session) { step(session, bridge.callback()); });
  } catch (const abi::__forced_unwind&) {
    throw;
  } catch (...) {
    bridge.rethrowPending();
    throw;
  }
  bridge.rethrowPending();
}

const Animation& animationOf(const Character& c) {
  if (!c.animation)
    throw Error(c.directory.string() +
                " has no animation (no pose.dmat, or no clip in the file); use Session.deform_pose");
  return *c.animation;
}

// The shortest text that reads back as t (like Python's repr); no Python calls,
// so it is safe without the GIL.
std::string secondsText(double t) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, t);
  return std::string(buffer, result.ptr);
}

double durationOf(const Animation& animation, py::handle duration) {
  if (duration.is_none()) return animation.defaultDuration();
  const double D = secondsArgument(duration, "duration");
  if (!(D > 0)) throw Error("duration must be positive, got " + secondsText(D));
  return D;
}

// The animation's pose at t seconds of a total duration D, as the CLI's
// `deform --time T [--duration D] [--loop]`: t must lie in [0, D] unless looping.
PoseParameters sampleAnimation(const Character& c, double t, double D, bool loop) {
  const Animation& animation = animationOf(c);
  if (!loop && (t < 0 || t > D))
    throw Error("time " + secondsText(t) + " is outside the animation, which lasts [0, " + secondsText(D) +
                "] s (pass loop=True to wrap)");
  return animation.sample(t, D, loop);
}

// Whether `dtype` (numpy.float64, numpy.float32, or anything numpy.dtype()
// accepts for them, e.g. "float32") asks for single precision; Error otherwise.
bool float32Requested(py::handle dtype) {
  const py::dtype d = py::dtype::from_args(py::reinterpret_borrow<py::object>(dtype));
  if (d.kind() == 'f' && (d.itemsize() == 4 || d.itemsize() == 8)) return d.itemsize() == 4;
  throw Error("dtype must be numpy.float64 or numpy.float32, got " +
              py::str(static_cast<py::handle>(d)).cast<std::string>());
}

// The deformed vertices of `pose` as a new array: #V x 3 float64 (F-ordered), or
// with float32 a C-ordered #V x 3 float32 array the deformer's float kernel
// fills in place (Session::deform's float overload on a map of its buffer).
// Releases the GIL while deforming.
py::object deformedVertices(PySession& s, const PoseParameters& pose, bool float32) {
  if (float32) {
    const auto nV = static_cast<py::ssize_t>(s.session->character().mesh.vertexCount());
    py::array_t<float, py::array::c_style> out({nV, py::ssize_t(3)});
    Eigen::Map<PositionsF> V(out.mutable_data(), nV, 3);
    s.locked([&](Session& session) { session.deform(pose, V); });
    return py::object(std::move(out));
  }
  Eigen::MatrixXd V = s.locked([&](Session& session) {
    Eigen::MatrixXd out;
    session.deform(pose, out);
    return out;
  });
  return py::cast(std::move(V));
}

std::shared_ptr<PluginManager> plugins() { return pluginManager(); }

Character loadWith(const PluginManager& manager, const fs::path& path, const std::string& animation,
                   const std::optional<std::string>& reader) {
  return call(true, [&] { return loadCharacter(manager.registry(), path, animation, reader.value_or("")); });
}

template <class Interface>
void describePlugins(py::list& out, const PluginList<Interface>& list, const char* kind) {
  for (const auto& p : list.all()) {
    py::dict d;
    d["kind"] = kind;
    d["name"] = p.name;
    d["description"] = p.description;
    d["library"] = p.library;
    d["extensions"] = py::cast(p.fileExtensions);
    py::dict capabilities;
    capabilities["needs_examples"] = p.capabilities.needsExamples;
    capabilities["least_squares_fit"] = p.capabilities.leastSquaresFit;
    capabilities["uses_character_weights"] = p.capabilities.usesCharacterWeights;
    d["capabilities"] = capabilities;
    py::list parameters;
    for (const auto& s : p.parameters) {
      py::dict q;
      q["name"] = s.name;
      q["type"] = toString(s.type);
      q["default"] = parameterValue(s.defaultValue);
      const bool numeric = s.type == ParameterType::Number || s.type == ParameterType::Integer;
      auto bound = [&](double x) -> py::object {
        if (!numeric || !std::isfinite(x)) return py::none();
        if (s.type == ParameterType::Integer) return py::int_(static_cast<long long>(x));
        return py::float_(x);
      };
      q["min"] = bound(s.minimum);
      q["max"] = bound(s.maximum);
      q["choices"] = py::cast(s.choices);
      q["help"] = s.help;
      parameters.append(q);
    }
    d["parameters"] = parameters;
    out.append(d);
  }
}

py::object matrixOrNone(bool present, Eigen::MatrixXd M) {
  if (!present) return py::none();
  return py::cast(std::move(M));
}

}  // namespace
}  // namespace skinning::python

using namespace skinning;
using namespace skinning::python;

PYBIND11_MODULE(skinning, m) {
  m.doc() =
      "Skeletal skinning: the framework's pipeline (character -> handles -> weights -> bound deformer -> "
      "deformed frames) with the plugins found at run time. See docs/python.md.";
  m.attr("__version__") = SKINNING_VERSION;
  registerErrorsAndWarnings(m);
  // numpy is imported, and pybind11's table of its C API filled, here, while the
  // import lock serialises us: pybind11 fills that table in a function-local
  // static whose initialisation imports numpy, and an import can release the
  // GIL; done on first use from two threads, one thread would wait for the
  // static while holding the GIL and the other for the GIL inside the import.
  py::module_::import("numpy");
  py::array_t<double> warmUp(0);
  py::array_t<int> warmUpInt(0);

  bindEvaluation(m);

  // ---- threads -------------------------------------------------------------
  m.def(
      "set_threads", [](int n) { setThreadCount(n); }, py::arg("n"),
      "Use up to n threads in the per-frame kernels, the binds and evaluate() (0: one per core, the default). "
      "Results are bit-identical for every n.");
  m.def(
      "threads", [] { return threadCount(); }, "The number of threads the kernels may use.");

  // ---- plugins -------------------------------------------------------------
  m.def(
      "plugins",
      [] {
        auto manager = plugins();
        const Registry& r = manager->registry();
        py::list out;
        describePlugins(out, r.deformers, "deformer");
        describePlugins(out, r.weightSolvers, "weight solver");
        describePlugins(out, r.handleSelectors, "handle selector");
        describePlugins(out, r.characterReaders, "character reader");
        describePlugins(out, r.characterWriters, "character writer");
        return out;
      },
      "The loaded plugins: a list of dicts {kind, name, description, library, extensions, capabilities, "
      "parameters: [{name, type, default, min, max, choices, help}]}. Loads the plugins on first use.");
  m.def(
      "refused_plugins",
      [] {
        py::list out;
        for (const auto& f : plugins()->failures()) out.append(py::make_tuple(f.file, f.reason));
        return out;
      },
      "Libraries found on the plugin search path but not loaded: a list of (file, reason).");
  m.def(
      "plugin_libraries", [] { return plugins()->libraries(); }, "The plugin library files that were loaded.");
  m.def(
      "plugin_search_path",
      [] {
        std::vector<std::string> out;
        for (const auto& p : PluginManager::defaultSearchPath()) out.push_back(p.string());
        return out;
      },
      "The folders searched for plugins, in order (SKINNING_PLUGIN_PATH, the executable's folder, the build "
      "tree's plugin folder).");

  // ---- characters ----------------------------------------------------------
  py::class_<PyCharacter, std::shared_ptr<PyCharacter>> character(
      m, "Character",
      "A rigged character: rest mesh, skeleton, animation, examples. Arrays are read-only views "
      "(F-ordered for 2-D ones) that keep the character alive.");
  character
      .def_property_readonly(
          "path", [](const PyCharacter& c) { return c.character->directory.string(); },
          "The dataset folder or the file it was read from.")
      .def_property_readonly(
          "V", [](py::object self) { return readOnlyView(self.cast<PyCharacter&>().character->mesh.V, self); },
          "Rest vertex positions, #V x 3 float64 (read-only, F-ordered view).")
      .def_property_readonly(
          "F", [](py::object self) { return readOnlyView(self.cast<PyCharacter&>().character->mesh.F, self); },
          "Triangles, #F x 3 int32 vertex indices, 0-based (read-only, F-ordered view).")
      .def_property_readonly("vertex_count", [](const PyCharacter& c) { return c.character->mesh.vertexCount(); })
      .def_property_readonly("face_count", [](const PyCharacter& c) { return c.character->mesh.faceCount(); })
      .def_property_readonly("bone_count", [](const PyCharacter& c) { return c.character->skeleton.boneCount(); })
      .def_property_readonly(
          "heads",
          [](py::object self) { return readOnlyView(self.cast<PyCharacter&>().character->skeleton.heads(), self); },
          "Rest bone heads, K x 3 float64 (read-only view).")
      .def_property_readonly(
          "tails",
          [](py::object self) { return readOnlyView(self.cast<PyCharacter&>().character->skeleton.tails(), self); },
          "Rest bone tails, K x 3 float64 (read-only view).")
      .def_property_readonly(
          "parents",
          [](py::object self) { return readOnlyView(self.cast<PyCharacter&>().character->skeleton.parents(), self); },
          "Parent bone of each bone, K int32, -1 for a root (read-only view).")
      .def_property_readonly("has_animation", [](const PyCharacter& c) { return c.character->animation.has_value(); })
      .def_property_readonly(
          "frame_count",
          [](const PyCharacter& c) { return c.character->animation ? c.character->animation->frameCount() : 0; },
          "Reference frames (pose.dmat) or clip keys of the animation; 0 without one.")
      .def_property_readonly(
          "default_duration",
          [](const PyCharacter& c) -> py::object {
            if (!c.character->animation) return py::none();
            return py::float_(c.character->animation->defaultDuration());
          },
          "Seconds the animation lasts when no duration is given (None without an animation).")
      .def_property_readonly("example_count", [](const PyCharacter& c) { return c.character->examples.size(); })
      .def_property_readonly("example_names",
                             [](const PyCharacter& c) {
                               std::vector<std::string> names;
                               for (const auto& e : c.character->examples) names.push_back(e.name);
                               return names;
                             })
      .def_property_readonly(
          "bone_names", [](const PyCharacter& c) { return c.character->boneNames; }, "K names, or an empty list.")
      .def_property_readonly(
          "has_weights", [](const PyCharacter& c) { return c.character->weights.has_value(); },
          "Whether the character came with skin weights (used by the 'file' weight solver).")
      .def_property_readonly(
          "weights",
          [](py::object self) -> py::object {
            const auto& w = self.cast<PyCharacter&>().character->weights;
            if (!w) return py::none();
            return readOnlyView(*w, self);
          },
          "The character's own weights, #V x K float64 (read-only view), or None.")
      .def_property_readonly(
          "clips",
          [](const PyCharacter& c) {
            py::list out;
            for (const auto& clip : c.character->clips) {
              py::dict d;
              d["name"] = clip.name;
              d["duration"] = clip.clip->duration();
              d["key_count"] = clip.clip->keyTimes().size();
              out.append(d);
            }
            return out;
          },
          "Animation clips of an imported file: [{name, duration, key_count}].")
      .def_property_readonly(
          "playing", [](const PyCharacter& c) { return animationDescription(*c.character); },
          "What the animation plays, as `skinning info` says it (chosen by the one rule of every host: the first "
          "clip, or every clip at once when they animate different joints, unless animation= names one); '' for "
          "course folders.")
      .def_property_readonly(
          "parts",
          [](const PyCharacter& c) {
            py::list out;
            for (const ImportedPart& part : c.character->parts) out.append(py::make_tuple(part.part, part.outcome));
            return out;
          },
          "Every mesh, skin and other part of an imported file and what became of it: [(part, outcome)].")
      .def(
          "sample_pose",
          [](const PyCharacter& c, py::object t, py::object duration, bool loop) {
            const Animation& animation = animationOf(*c.character);
            const double D = durationOf(animation, duration);
            const double seconds = secondsArgument(t, "t");
            return poseToDict(call(false, [&] { return sampleAnimation(*c.character, seconds, D, loop); }));
          },
          py::arg("t"), py::arg("duration") = py::none(), py::arg("loop") = false,
          "The animation's pose parameters at t seconds, as a dict accepted by Session.deform_pose(**pose).")
      .def(
          "bone_pose",
          [](const PyCharacter& c, int bone, double twist, double bend, double side) {
            const Skeleton& skeleton = c.character->skeleton;
            return poseToDict(call(false, [&] {
              if (bone < 0 || bone >= skeleton.boneCount())
                throw Error("bone_pose: bone " + std::to_string(bone) + " is not in [0, " +
                            std::to_string(skeleton.boneCount()) + ")");
              std::vector<BoneRotation> edits(static_cast<std::size_t>(skeleton.boneCount()));
              edits[static_cast<std::size_t>(bone)] = {twist, bend, side};
              PoseParameters pose = PoseParameters::rest(skeleton.boneCount());
              applyBoneRotations(skeleton, edits, pose);
              return pose;
            }));
          },
          py::arg("bone"), py::arg("twist") = 0.0, py::arg("bend") = 0.0, py::arg("side") = 0.0,
          "The rest pose with one bone rotated about its own axes (degrees: twist along the bone, bend and "
          "side across it), as the viewer's --bone B --twist T --pose rest; a dict for Session.deform_pose(**pose).")
      .def("__repr__", [](const PyCharacter& c) {
        return "<skinning.Character '" + c.character->directory.string() +
               "': " + std::to_string(c.character->mesh.vertexCount()) + " vertices, " +
               std::to_string(c.character->mesh.faceCount()) + " faces, " +
               std::to_string(c.character->skeleton.boneCount()) + " bones>";
      });

  m.def(
      "load",
      [](const fs::path& path, const std::string& animation, std::optional<std::string> reader) {
        auto manager = plugins();
        auto c = std::make_shared<const Character>(loadWith(*manager, path, animation, reader));
        auto bench = Workbench::create(manager->registry(), c);
        return std::make_shared<PyCharacter>(PyCharacter{manager, std::move(c), std::move(bench)});
      },
      py::arg("path"), py::arg("animation") = "", py::arg("reader") = py::none(),
      "Loads a character: a course-format folder, or a file a character reader plugin takes (.gltf, .glb, ...). "
      "animation: '' (the default clip: the first, or every clip at once when they animate different joints), 'all' "
      "(one after another), 'together', a clip index ('0') or a clip name. reader: a reader plugin name to force.");
  m.def(
      "default_handle_selector", [](const PyCharacter& c) { return defaultHandleSelector(*c.character); },
      py::arg("character"),
      "The handle selector hosts use when none is named: 'file' for a dataset folder with handles.dmat, else "
      "'cylinder'.");

  // ---- sessions ------------------------------------------------------------
  py::class_<PySession>(m, "Session",
                        "One pipeline: handles -> weights -> bound deformer -> deformed shapes. Each step "
                        "invalidates the ones after it; a failed step keeps the previous state.")
      .def(py::init([](const PyCharacter& c) {
             auto s = std::make_unique<PySession>();
             s->plugins = c.plugins;
             s->session = call(true, [&] { return std::shared_ptr<Session>(c.workbench->session()); });
             return s;
           }),
           py::arg("character"),
           "A session on the character (shared, not copied). Sessions of one character share the handles and "
           "weights they compute by method, as the viewer's views and the evaluation's cells do.")
      .def(py::init([](const fs::path& path, const std::string& animation, std::optional<std::string> reader) {
             auto s = std::make_unique<PySession>();
             s->plugins = plugins();
             auto c = std::make_shared<const Character>(loadWith(*s->plugins, path, animation, reader));
             s->session = std::shared_ptr<Session>(Workbench::create(s->plugins->registry(), std::move(c))->session());
             return s;
           }),
           py::arg("path"), py::arg("animation") = "", py::arg("reader") = py::none(),
           "A session on the character at path (as load()).")
      .def_property_readonly(
          "character",
          [](PySession& s) {
            return std::make_shared<PyCharacter>(
                PyCharacter{s.plugins, s.session->sharedCharacter(), s.session->workbench()});
          },
          "The session's character (no copy).")
      .def(
          "select_handles",
          [](PySession& s, std::optional<std::string> name, py::object parameters) {
            MethodChoice choice{name.value_or(""), parameterAssignments(parameters)};  // "": the default
            s.locked([&](Session& session) { session.selectHandles(choice); });
          },
          py::arg("name") = py::none(), py::arg("parameters") = py::none(),
          "Selects handles with a handle selector plugin (default: default_handle_selector(character)). "
          "parameters: dict or list of 'key=value'.")
      .def(
          "set_handles",
          [](PySession& s, py::object handles) {
            Eigen::VectorXi H = handlesArgument(handles, s.session->character().skeleton.boneCount());
            s.locked([&](Session& session) { session.setHandles(std::move(H)); });
          },
          py::arg("handles"), "Sets the handles: #V integers, a bone index or -1 (copied).")
      .def_property_readonly(
          "handles",
          [](PySession& s) -> py::object {
            auto [present, H] = s.locked([](Session& session) {
              return session.hasHandles() ? std::pair(true, session.handles()) : std::pair(false, Eigen::VectorXi());
            });
            if (!present) return py::none();
            return py::cast(std::move(H));
          },
          "A copy of the handles, #V int32 (bone index or -1), or None.")
      .def(
          "handle_statistics",
          [](PySession& s) {
            return statisticsDict(s.locked([](Session& session) { return session.handlesResult().statistics; }));
          },
          "Measurements of the last select_handles ({} after set_handles).")
      .def(
          "solve_weights",
          [](PySession& s, std::optional<std::string> name, py::object parameters, py::object progress) {
            const MethodChoice choice{name.value_or(""), parameterAssignments(parameters)};  // "": the default
            withProgress(s, progress, [&](Session& session, const ProgressCallback& callback) {
              session.solveWeights(choice, callback);
            });
          },
          py::arg("name") = py::none(), py::arg("parameters") = py::none(), py::arg("progress") = py::none(),
          "Solves the weights with a weight solver plugin (releases the GIL). progress(fraction, stage) may return "
          "False to cancel (skinning.Cancelled); Ctrl-C interrupts.")
      .def(
          "set_weights",
          [](PySession& s, py::object weights) {
            const Character& c = s.session->character();
            Eigen::MatrixXd W =
                matrixArgument(weights, "weights", "#V x K", c.mesh.vertexCount(), c.skeleton.boneCount());
            s.locked([&](Session& session) { session.setWeights(std::move(W)); });
          },
          py::arg("weights"), "Sets the weights: #V x K numbers, C- or F-ordered (copied).")
      .def_property_readonly(
          "weights",
          [](PySession& s) {
            auto [present, W] = s.locked([](Session& session) {
              return session.hasWeights() ? std::pair(true, session.weights()) : std::pair(false, Eigen::MatrixXd());
            });
            return matrixOrNone(present, std::move(W));
          },
          "A copy of the weights, #V x K float64 (F-ordered), or None.")
      .def(
          "weight_statistics",
          [](PySession& s) {
            return statisticsDict(s.locked([](Session& session) { return session.weightsResult().statistics; }));
          },
          "Measurements of the last solve_weights ({} after set_weights).")
      .def(
          "bind",
          [](PySession& s, std::optional<std::string> name, py::object parameters, py::object progress) {
            const MethodChoice choice{name.value_or(""), parameterAssignments(parameters)};  // "": the default
            withProgress(s, progress, [&](Session& session, const ProgressCallback& callback) {
              session.bindDeformer(choice, callback);
            });
          },
          py::arg("name") = py::none(), py::arg("parameters") = py::none(), py::arg("progress") = py::none(),
          "Binds a deformer plugin to the weights (releases the GIL); progress as for solve_weights.")
      .def(
          "statistics",
          [](PySession& s) {
            return statisticsDict(s.locked([](Session& session) { return session.deformer().statistics(); }));
          },
          "Measurements of the bound deformer (bind and the last deform).")
      .def(
          "deform",
          [](PySession& s, py::object t, py::object duration, bool loop, py::object dtype) {
            const Character& c = s.session->character();
            const double D = durationOf(animationOf(c), duration);
            const double seconds = secondsArgument(t, "t");
            const bool float32 = float32Requested(dtype);
            return deformedVertices(s, sampleAnimation(c, seconds, D, loop), float32);
          },
          py::arg("t"), py::arg("duration") = py::none(), py::arg("loop") = false,
          py::arg("dtype") = py::module_::import("numpy").attr("float64"),
          "Deformed vertices, #V x 3 float64 (new F-ordered array), of the animation at t seconds for a total "
          "duration (default: character.default_duration); t in [0, duration] unless loop. dtype=numpy.float32: "
          "a new C-ordered #V x 3 float32 array that the deformer fills directly (lbs/dqs with "
          "precision=float32 compute it in single-precision storage; others round their double result). Releases "
          "the GIL.")
      .def(
          "deform_frames",
          [](PySession& s, py::object times, py::object duration, bool loop, py::object dtype) {
            const Character& c = s.session->character();
            const bool float32 = float32Requested(dtype);
            const double D = durationOf(animationOf(c), duration);
            const Eigen::MatrixXd T =
                matrixArgument(py::module_::import("numpy").attr("asarray")(times, "float64").attr("reshape")(-1, 1),
                               "times", "a sequence of seconds");
            if (!T.allFinite()) throw Error("times must be finite");
            const auto n = static_cast<py::ssize_t>(T.rows());
            const auto nV = static_cast<py::ssize_t>(c.mesh.vertexCount());
            if (float32) {  // each frame filled in place by the float deform
              py::array_t<float, py::array::c_style> out({n, nV, py::ssize_t(3)});
              float* data = out.mutable_data();
              s.locked([&](Session& session) {
                for (py::ssize_t i = 0; i < n; ++i) {
                  Eigen::Map<PositionsF> V(data + i * nV * 3, nV, 3);
                  session.deform(sampleAnimation(c, T(i, 0), D, loop), V);
                }
              });
              return py::object(std::move(out));
            }
            py::array_t<double> out({n, nV, py::ssize_t(3)});
            double* data = out.mutable_data();
            s.locked([&](Session& session) {
              Eigen::MatrixXd V;
              for (py::ssize_t i = 0; i < n; ++i) {
                session.deform(sampleAnimation(c, T(i, 0), D, loop), V);
                Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(data + i * nV * 3, nV, 3) = V;
              }
            });
            return py::object(std::move(out));
          },
          py::arg("times"), py::arg("duration") = py::none(), py::arg("loop") = false,
          py::arg("dtype") = py::module_::import("numpy").attr("float64"),
          "deform() at each of the times: n x #V x 3 float64 (new C-ordered array), one GIL release for all; "
          "dtype=numpy.float32 as for deform(), each frame written in place.")
      .def(
          "deform_pose",
          [](PySession& s, py::object rotations, py::object translations, py::object world, py::object stretch,
             py::object dtype) {
            const int K = s.session->character().skeleton.boneCount();
            const PoseParameters pose =
                call(false, [&] { return poseArgument(K, rotations, translations, world, stretch); });
            return deformedVertices(s, pose, float32Requested(dtype));
          },
          py::arg("rotations"), py::arg("translations") = py::none(), py::arg("world_translation") = py::none(),
          py::arg("stretch") = py::none(), py::arg("dtype") = py::module_::import("numpy").attr("float64"),
          "Deformed vertices (#V x 3, new F-ordered array) for pose parameters: rotations K x 4 unit quaternions "
          "(x, y, z, w), each bone's rotation relative to its parent about its rest head (as a pose.dmat frame); "
          "translations K x 3 head displacements; world_translation 3; stretch K x 3 x 3; dtype as for deform(). "
          "Releases the GIL.")
      .def(
          "unposed_examples",
          [](PySession& s) { return s.locked([](Session& session) { return session.unposedExamples(); }); },
          "The bound deformer's unposed example shapes (list of #V x 3 arrays; empty for most deformers).")
      .def_property_readonly("has_handles",
                             [](PySession& s) { return s.locked([](Session& x) { return x.hasHandles(); }); })
      .def_property_readonly("has_weights",
                             [](PySession& s) { return s.locked([](Session& x) { return x.hasWeights(); }); })
      .def_property_readonly("has_deformer",
                             [](PySession& s) { return s.locked([](Session& x) { return x.hasDeformer(); }); })
      .def_property_readonly("deformer_name",
                             [](PySession& s) -> py::object {
                               auto [bound, name] =
                                   s.locked([](Session& x) { return std::pair(x.hasDeformer(), x.deformerName()); });
                               if (!bound) return py::none();
                               return py::str(name);
                             })
      .def_property_readonly("handles_milliseconds",
                             [](PySession& s) { return s.locked([](Session& x) { return x.handlesMilliseconds(); }); })
      .def_property_readonly("weights_milliseconds",
                             [](PySession& s) { return s.locked([](Session& x) { return x.weightsMilliseconds(); }); })
      .def_property_readonly("bind_milliseconds",
                             [](PySession& s) { return s.locked([](Session& x) { return x.bindMilliseconds(); }); })
      .def("__repr__", [](PySession& s) {
        auto [handles, weights, deformer] = s.locked([](Session& x) {
          return std::tuple(x.hasHandles(), x.hasWeights(), x.hasDeformer() ? x.deformerName() : std::string());
        });
        return "<skinning.Session '" + s.session->character().directory.string() + "': handles " +
               (handles ? "set" : "none") + ", weights " + (weights ? "set" : "none") + ", deformer " +
               (deformer.empty() ? "none" : "'" + deformer + "'") + ">";
      });
}
