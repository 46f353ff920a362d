#pragma once
// The kinds of plugins: three kinds of methods, and character readers (formats). Each is small on purpose: a plugin is
// one method, configured by its declared parameters (see registry.h), and pure computation: no GUI, no global state.
//
// Lifecycle of a character session (who calls what):
//   handles = HandleSelector::select(character)                  once
//   W       = WeightSolver::solve(character, handles)            once
//   Deformer::bind({rest mesh, skeleton, W, handles, examples})  once: precompute
//   for each frame: pose = forwardKinematics(...);
//                   Deformer::deform(pose, V)                     fast, per frame
//
// RULE: any change to these classes or to any header registry.h reaches (character.h,
// animation.h, mesh.h, skeleton.h, rotation.h, parameters.h, error.h, ...) must bump
// SKINNING_PLUGIN_API_VERSION in registry.h, so stale plugins are refused at load;
// ctest abi.plugin_api checks it (see the comment there).
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "skinning/animation.h"
#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/node_animation.h"

namespace skinning {

// Named numbers a method measured during its last solve or bind (for example
// "partition of unity error before clamping", "stitching residual"); hosts print them.
using Statistics = std::vector<std::pair<std::string, double>>;
// The value of the statistic called `name` (the first, if repeated), or nothing.
inline std::optional<double> findStatistic(const Statistics& statistics, std::string_view name) {
  for (const auto& [key, value] : statistics)
    if (key == name) return value;
  return std::nullopt;
}

// Reports progress in [0, 1] with a stage label; returns false to request
// cancellation (the method then throws skinning::Cancelled). May be empty.
using ProgressCallback = std::function<bool(double fraction, std::string_view stage)>;

// Chooses the handle vertices H_k of each bone (section 4.1).
class HandleSelector {
 public:
  virtual ~HandleSelector() = default;
  // Returns #V integers: the bone that vertex i is a handle of, or -1. Handles are
  // disjoint by construction (one bone per vertex). Throws Error on failure.
  virtual Eigen::VectorXi select(const Character& character) = 0;
  // Measurements of the last select() (e.g. bones that got no vertex); empty by default.
  virtual Statistics statistics() const { return {}; }
};

// Computes skinning weights from handles (section 4.2).
class WeightSolver {
 public:
  virtual ~WeightSolver() = default;
  // handles: #V bone indices or -1. Returns #V x K weights: finite, in [0, 1],
  // rows summing to 1, exactly 1 (0) on the bone's own (other bones') handles.
  virtual Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi& handles,
                                const ProgressCallback& progress = {}) = 0;
  // Measurements of the last solve(); empty by default.
  virtual Statistics statistics() const { return {}; }
};

struct BindInput {
  const Mesh& rest;  // rest shape S_0
  const Skeleton& skeleton;
  const Eigen::MatrixXd& weights;            // #V x K
  const Eigen::VectorXi& handles;            // #V, bone index or -1
  const std::vector<ExamplePose>& examples;  // may be empty
};

// Deforms the rest mesh to a skeleton pose (sections 5-8).
class Deformer {
 public:
  virtual ~Deformer() = default;
  // Precomputes everything that does not depend on the pose (factorizations,
  // sparse weights, example data). Throws Error for unusable input.
  virtual void bind(const BindInput& input, const ProgressCallback& progress = {}) = 0;
  // V: resized to #V x 3 and filled with the deformed positions. Requires bind().
  virtual void deform(const SkeletonPose& pose, Eigen::MatrixXd& V) = 0;
  // The same in single precision, into a buffer the host owns (PositionsF in
  // mesh.h: row-major #V x 3 floats, e.g. a float32 .npy frame or numpy array,
  // mapped without a copy). V must already be #V x 3: it cannot be resized, and
  // any other size is an Error (V is then left as it was). The default runs
  // deform() in double and rounds each coordinate to the nearest float, which is
  // right for every deformer; a deformer with a float kernel (lbs, dqs with
  // precision=float32) overrides it. A distinct name rather than an overload of
  // deform(), so a deformer overriding only deform() does not hide it.
  virtual void deformFloat(const SkeletonPose& pose, Eigen::Ref<PositionsF> V);
  // Deformers that learn from example shapes return them unposed (#V x 3 each,
  // in the order of BindInput::examples); others return nothing.
  virtual std::vector<Eigen::MatrixXd> unposedExamples() const { return {}; }
  // Measurements of bind() and the last deform(); empty by default.
  virtual Statistics statistics() const { return {}; }
};

// Reads characters from files of one format family (glTF, FBX, ...), chosen by
// the file's extension (PluginInfo::fileExtensions).
class CharacterReader {
 public:
  virtual ~CharacterReader() = default;
  // Returns the character of `file`: the skinned mesh (#V x 3, #F x 3 triangles,
  // vertices in the file's order), the skeleton (one bone per skin joint, parents
  // the nearest joint ancestors, heads at the joints' bind positions), the skin
  // weights when the file has them (Character::weights, #V x K, rows summing to
  // 1), bone names, and every animation clip (Character::clips; `animation` is
  // left for the host to choose). Throws FileError naming the file and the
  // problem; never crashes on a malformed file.
  virtual Character read(const std::filesystem::path& file) = 0;
};

// What an export writes: a character and F frames of its animation, either as a
// skinned rig (weights and per-frame poses: any glTF viewer plays it, with LBS)
// or baked (per-frame deformed positions, e.g. as morph targets keyed in time, so
// DQS, per-face or context results play in Blender).
struct CharacterExport {
  const Character& character;           // mesh, skeleton, bone names
  Eigen::MatrixXd weights;              // #V x K skinning weights (skinned; rows sum to 1)
  std::vector<double> times;            // F frame times in seconds, increasing, from 0
  std::vector<PoseParameters> poses;    // F poses (skinned; also the baked frames' skeleton)
  std::vector<Eigen::MatrixXd> frames;  // F deformed #V x 3 positions (baked); empty for skinned
  std::string method;                   // what made the frames, for the file's metadata
  // Skinned exports of a clip read from a file (animationExport's keepClips):
  // the clips as the file held them, played one after another (one clip, or the
  // parts of `--animation all`), all of one node hierarchy and skin. A writer
  // that can hold node hierarchies writes these (every key with its
  // interpolation: STEP, LINEAR, CUBICSPLINE) instead of `poses`, so the motion
  // between keys is kept too. timeScale stretches their key times (an export
  // lasting D seconds of a clip lasting d: D / d). Empty otherwise.
  std::vector<std::shared_ptr<const NodeAnimation>> clips;
  double timeScale = 1;
};

// Writes characters to files of one format family, chosen by extension.
class CharacterWriter {
 public:
  virtual ~CharacterWriter() = default;
  // Writes `what` to `file`, all or nothing (io::writeFileAtomically). Throws
  // Error naming the file when it cannot be written or the format cannot hold
  // the data.
  virtual void write(const std::filesystem::path& file, const CharacterExport& what) = 0;
};

}  // namespace skinning
