#include "gltf_writer.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "skinning/io/output_file.h"

namespace skinning::plugins {
namespace {

// One buffer; every accessor gets its own 4-byte aligned buffer view.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  // A FLOAT accessor of `type` (TINYGLTF_TYPE_*) over count x components values;
  // withBounds adds min/max (required for POSITION and animation inputs).
  int floats(const std::vector<float>& values, int type, bool withBounds, int target = 0) {
    const int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(type));
    const std::size_t count = values.size() / static_cast<std::size_t>(components);
    const int accessor =
        add(values.data(), values.size() * sizeof(float), count, type, TINYGLTF_COMPONENT_TYPE_FLOAT, target);
    if (withBounds && count > 0) {
      auto& a = model_.accessors[accessor];
      a.minValues.assign(components, std::numeric_limits<double>::infinity());
      a.maxValues.assign(components, -std::numeric_limits<double>::infinity());
      for (std::size_t i = 0; i < count; ++i)
        for (int c = 0; c < components; ++c) {
          const double v = values[i * components + c];
          a.minValues[c] = std::min(a.minValues[c], v);
          a.maxValues[c] = std::max(a.maxValues[c], v);
        }
    }
    return accessor;
  }
  template <class T>
  int integers(const std::vector<T>& values, int type, int componentType, int target = 0) {
    const int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(type));
    return add(values.data(), values.size() * sizeof(T), values.size() / static_cast<std::size_t>(components), type,
               componentType, target);
  }

 private:
  int add(const void* data, std::size_t bytes, std::size_t count, int type, int componentType, int target) {
    auto& buffer = model_.buffers[0].data;
    while (buffer.size() % 4) buffer.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    view.target = target;
    buffer.insert(buffer.end(), static_cast<const unsigned char*>(data),
                  static_cast<const unsigned char*>(data) + bytes);
    model_.bufferViews.push_back(view);
    tinygltf::Accessor a;
    a.bufferView = static_cast<int>(model_.bufferViews.size()) - 1;
    a.byteOffset = 0;
    a.componentType = componentType;
    a.count = count;
    a.type = type;
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }
  tinygltf::Model& model_;
};

std::vector<float> rowsAsFloats(const Eigen::MatrixXd& M) {
  std::vector<float> out(static_cast<std::size_t>(M.size()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index c = 0; c < M.cols(); ++c) out[i * M.cols() + c] = static_cast<float>(M(i, c));
  return out;
}

// Weights as sets of four (joint, weight) per vertex, float32 rows summing to 1.
void addWeights(BufferBuilder& buffers, const Eigen::MatrixXd& W, tinygltf::Primitive& primitive) {
  const Eigen::Index n = W.rows();
  std::vector<std::vector<std::pair<int, double>>> rows(static_cast<std::size_t>(n));
  std::size_t most = 1;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      if (W(i, k) > 0) rows[i].emplace_back(static_cast<int>(k), W(i, k));
    std::sort(rows[i].begin(), rows[i].end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    most = std::max(most, rows[i].size());
  }
  const std::size_t sets = (most + 3) / 4;
  std::vector<std::vector<std::uint16_t>> joints(sets, std::vector<std::uint16_t>(4 * n, 0));
  std::vector<std::vector<float>> weights(sets, std::vector<float>(4 * n, 0.0f));
  for (Eigen::Index i = 0; i < n; ++i) {
    double sum = 0;
    for (const auto& [k, w] : rows[i]) sum += w;
    float floatSum = 0;
    for (std::size_t j = 0; j < rows[i].size(); ++j) {
      const float w = static_cast<float>(rows[i][j].second / sum);
      joints[j / 4][4 * i + j % 4] = static_cast<std::uint16_t>(rows[i][j].first);
      weights[j / 4][4 * i + j % 4] = w;
      floatSum += w;
    }
    // The rounding of float32 goes to the largest weight, so the row sums to 1.
    if (!rows[i].empty()) weights[0][4 * i] += 1.0f - floatSum;
  }
  for (std::size_t s = 0; s < sets; ++s) {
    primitive.attributes["JOINTS_" + std::to_string(s)] = buffers.integers(
        joints[s], TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["WEIGHTS_" + std::to_string(s)] =
        buffers.floats(weights[s], TINYGLTF_TYPE_VEC4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  }
}

std::vector<double> asVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A sampler (input and output accessors, interpolation) and the channel that applies it to `path` of `node`.
void addChannel(tinygltf::Animation& animation, int input, int output, const char* interpolation, int node,
                const std::string& path) {
  tinygltf::AnimationSampler sampler;
  sampler.input = input;
  sampler.output = output;
  sampler.interpolation = interpolation;
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

const char* interpolationName(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::Step:
      return "STEP";
    case Interpolation::CubicSpline:
      return "CUBICSPLINE";
    case Interpolation::Linear:
      break;
  }
  return "LINEAR";
}

// One sampler and channel for a node's track. Key times are stretched by
// `scale`; CUBICSPLINE tangents (per second) shrink by it, so the curve keeps
// its shape in the stretched time.
template <class T, class Components>
void addTrack(BufferBuilder& buffers, tinygltf::Animation& animation, const KeyTrack<T>& track, int node,
              const char* path, int type, double scale, const Components& components) {
  if (track.empty()) return;
  std::vector<float> input;
  for (double t : track.times) input.push_back(static_cast<float>(t * scale));
  const bool cubic = track.interpolation == Interpolation::CubicSpline;
  std::vector<float> output;
  for (std::size_t i = 0; i < track.values.size(); ++i) {
    const double factor = cubic && i % 3 != 1 ? 1.0 / scale : 1.0;
    for (double x : components(track.values[i])) output.push_back(static_cast<float>(factor * x));
  }
  addChannel(animation, buffers.floats(input, TINYGLTF_TYPE_SCALAR, true), buffers.floats(output, type, false),
             interpolationName(track.interpolation), node, path);
}

// The clips' node hierarchy as nodes 1 + n (below the mesh node 0), their skin,
// and one animation per clip with every track as the file held it.
void addNodeRig(BufferBuilder& buffers, tinygltf::Model& model, tinygltf::Scene& scene, const CharacterExport& what) {
  const NodeAnimation& first = *what.clips.front();
  const NodeHierarchy& nodes = first.nodes();
  const int N = static_cast<int>(nodes.parent.size());
  for (int n = 0; n < N; ++n) {
    tinygltf::Node node;
    node.name = n < static_cast<int>(nodes.names.size()) ? nodes.names[n] : std::string();
    const NodeTransform& rest = nodes.rest[n];
    if (!rest.translation.isZero(0)) node.translation = asVector(rest.translation);
    const Eigen::Quaterniond q = rest.rotation.normalized();
    if (!q.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0)) node.rotation = {q.x(), q.y(), q.z(), q.w()};
    if (!rest.scale.isOnes(0)) node.scale = asVector(rest.scale);
    model.nodes.push_back(node);
  }
  for (int n = 0; n < N; ++n) {
    if (nodes.parent[n] >= 0)
      model.nodes[1 + nodes.parent[n]].children.push_back(1 + n);
    else
      scene.nodes.push_back(1 + n);
  }
  tinygltf::Skin skin;
  std::vector<float> inverseBind;
  for (std::size_t k = 0; k < first.jointNodes().size(); ++k) {
    skin.joints.push_back(1 + first.jointNodes()[k]);
    const Eigen::Matrix4f ibm = first.inverseBind()[k].cast<float>();
    inverseBind.insert(inverseBind.end(), ibm.data(), ibm.data() + 16);  // column-major, as glTF
  }
  skin.inverseBindMatrices = buffers.floats(inverseBind, TINYGLTF_TYPE_MAT4, false);
  model.skins.push_back(skin);
  model.nodes[0].skin = 0;
  const auto vector3 = [](const Eigen::Vector3d& v) { return std::array<double, 3>{v.x(), v.y(), v.z()}; };
  const auto quaternion = [](const Eigen::Quaterniond& q) { return std::array<double, 4>{q.x(), q.y(), q.z(), q.w()}; };
  for (const auto& clip : what.clips) {
    tinygltf::Animation animation;
    animation.name = clip->name();
    for (int n = 0; n < N; ++n) {
      const NodeTracks& t = clip->tracks()[n];
      addTrack(buffers, animation, t.translation, 1 + n, "translation", TINYGLTF_TYPE_VEC3, what.timeScale, vector3);
      addTrack(buffers, animation, t.rotation, 1 + n, "rotation", TINYGLTF_TYPE_VEC4, what.timeScale, quaternion);
      addTrack(buffers, animation, t.scale, 1 + n, "scale", TINYGLTF_TYPE_VEC3, what.timeScale, vector3);
    }
    if (!animation.channels.empty()) model.animations.push_back(animation);
  }
}

}  // namespace

void GltfWriter::write(const std::filesystem::path& file, const CharacterExport& what) {
  const Character& c = what.character;
  const Eigen::Index n = c.mesh.vertexCount();
  const int K = c.skeleton.boneCount();
  const std::size_t F = what.times.size();
  const bool baked = !what.frames.empty();
  if (baked && what.frames.size() != F)
    throw Error(file.string() + ": " + std::to_string(what.frames.size()) + " baked frames for " + std::to_string(F) +
                " times");
  if (!baked && (what.weights.rows() != n || what.weights.cols() != K))
    throw Error(file.string() + ": a skinned export needs #V x K weights");
  if (!baked && what.poses.size() != F) throw Error(file.string() + ": one pose per frame time is needed");
  if (!baked && !what.clips.empty()) {
    if (!(what.timeScale > 0) || !std::isfinite(what.timeScale))
      throw Error(file.string() + ": the clips' time scale must be positive");
    for (const auto& clip : what.clips)
      if (!clip || clip->jointNodes() != what.clips.front()->jointNodes() ||
          clip->nodes().parent != what.clips.front()->nodes().parent ||
          static_cast<int>(clip->jointNodes().size()) != K)
        throw Error(file.string() + ": the clips to keep are not of one node hierarchy and skin of " +
                    std::to_string(K) + " joints");
  }
  if (K > 65535) throw Error(file.string() + ": glTF joint indices hold at most 65535 bones");
  for (std::size_t f = 0; f < F; ++f)
    if (!std::isfinite(what.times[f]) || (f > 0 && !(what.times[f] > what.times[f - 1])))
      throw Error(file.string() + ": frame times must be finite and increasing");

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "skinning framework (" + (what.method.empty() ? std::string("export") : what.method) + ")";
  BufferBuilder buffers(model);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] =
      buffers.floats(rowsAsFloats(c.mesh.V), TINYGLTF_TYPE_VEC3, true, TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<std::uint32_t> indices(static_cast<std::size_t>(c.mesh.F.size()));
  for (Eigen::Index f = 0; f < c.mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<std::uint32_t>(c.mesh.F(f, k));
  primitive.indices = buffers.integers(indices, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                       TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);

  std::vector<float> times(what.times.begin(), what.times.end());
  const int input = F > 0 ? buffers.floats(times, TINYGLTF_TYPE_SCALAR, true) : -1;
  tinygltf::Animation animation;
  animation.name = what.method.empty() ? "animation" : what.method;

  tinygltf::Mesh mesh;
  mesh.name = "character";
  tinygltf::Node meshNode;
  meshNode.name = "character";
  meshNode.mesh = 0;
  model.nodes.push_back(meshNode);  // node 0
  tinygltf::Scene scene;
  scene.nodes.push_back(0);

  if (baked) {
    // One morph target per frame, shown one at a time.
    for (std::size_t f = 0; f < F; ++f) {
      const Eigen::MatrixXd D = what.frames[f] - c.mesh.V;
      primitive.targets.push_back(
          {{"POSITION", buffers.floats(rowsAsFloats(D), TINYGLTF_TYPE_VEC3, true, TINYGLTF_TARGET_ARRAY_BUFFER)}});
    }
    mesh.weights.assign(F, 0.0);
    if (F > 0) mesh.weights[0] = 1.0;
    std::vector<float> keyed(F * F, 0.0f);
    for (std::size_t f = 0; f < F; ++f) keyed[f * F + f] = 1.0f;
    addChannel(animation, input, buffers.floats(keyed, TINYGLTF_TYPE_SCALAR, false), "LINEAR", 0, "weights");
  } else if (!what.clips.empty()) {
    addWeights(buffers, what.weights, primitive);
    addNodeRig(buffers, model, scene, what);
  } else {
    addWeights(buffers, what.weights, primitive);
    // Joint nodes: bone b is node 1 + b, placed at its head relative to its parent.
    const Eigen::MatrixXd& H = c.skeleton.heads();
    tinygltf::Skin skin;
    std::vector<float> inverseBind;
    for (int b = 0; b < K; ++b) {
      tinygltf::Node joint;
      joint.name = b < static_cast<int>(c.boneNames.size()) ? c.boneNames[b] : "bone " + std::to_string(b);
      const int p = c.skeleton.parent(b);
      const Eigen::Vector3d offset =
          H.row(b).transpose() - (p >= 0 ? Eigen::Vector3d(H.row(p).transpose()) : Eigen::Vector3d::Zero());
      joint.translation = asVector(offset);
      model.nodes.push_back(joint);
      skin.joints.push_back(1 + b);
      Eigen::Matrix4f ibm = Eigen::Matrix4f::Identity();
      ibm.topRightCorner<3, 1>() = -H.row(b).transpose().cast<float>();
      inverseBind.insert(inverseBind.end(), ibm.data(), ibm.data() + 16);  // column-major, as glTF
    }
    for (int b = 0; b < K; ++b) {
      const int p = c.skeleton.parent(b);
      if (p >= 0)
        model.nodes[1 + p].children.push_back(1 + b);
      else
        scene.nodes.push_back(1 + b);
    }
    skin.inverseBindMatrices = buffers.floats(inverseBind, TINYGLTF_TYPE_MAT4, false);
    model.skins.push_back(skin);
    model.nodes[0].skin = 0;
    // Joint-local TRS per frame: G_b = X_b * translate(h_b), local = G_parent^-1 G_b.
    std::vector<std::vector<float>> T(K), R(K), S(K);
    int sheared = 0;
    for (std::size_t f = 0; f < F; ++f) {
      const SkeletonPose pose = forwardKinematics(c.skeleton, what.poses[f]);
      std::vector<Eigen::Matrix4d> G(K);
      for (int b = 0; b < K; ++b) {
        Eigen::Matrix4d X = Eigen::Matrix4d::Identity();
        X.topRows<3>() = pose.affine[b];
        Eigen::Matrix4d bind = Eigen::Matrix4d::Identity();
        bind.topRightCorner<3, 1>() = H.row(b).transpose();
        G[b] = X * bind;
      }
      for (int b = 0; b < K; ++b) {
        const int p = c.skeleton.parent(b);
        const Eigen::Matrix4d L = p >= 0 ? Eigen::Matrix4d(G[p].inverse() * G[b]) : G[b];
        const Eigen::Matrix3d A = L.topLeftCorner<3, 3>();
        const Eigen::Quaterniond q = rotationOfPolarDecomposition(A);
        const Eigen::Matrix3d stretch = q.toRotationMatrix().transpose() * A;
        const Eigen::Vector3d scale = stretch.diagonal();
        if ((stretch - Eigen::Matrix3d(scale.asDiagonal())).cwiseAbs().maxCoeff() > 1e-6) ++sheared;
        const Eigen::Vector3d t = L.topRightCorner<3, 1>();
        T[b].insert(T[b].end(), {float(t.x()), float(t.y()), float(t.z())});
        R[b].insert(R[b].end(), {float(q.x()), float(q.y()), float(q.z()), float(q.w())});
        S[b].insert(S[b].end(), {float(scale.x()), float(scale.y()), float(scale.z())});
      }
    }
    if (sheared)
      warn(file.string() + ": " + std::to_string(sheared) +
           " joint transforms have shear, which glTF's TRS cannot hold; their nearest TRS was written");
    for (int b = 0; b < K && F > 0; ++b) {
      const std::pair<const char*, std::pair<std::vector<float>*, int>> channels[] = {
          {"translation", {&T[b], TINYGLTF_TYPE_VEC3}},
          {"rotation", {&R[b], TINYGLTF_TYPE_VEC4}},
          {"scale", {&S[b], TINYGLTF_TYPE_VEC3}}};
      for (const auto& [path, data] : channels) {
        addChannel(animation, input, buffers.floats(*data.first, data.second, false), "LINEAR", 1 + b, path);
      }
    }
  }
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  if (F > 0 && what.clips.empty()) model.animations.push_back(animation);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.buffers[0].uri.clear();

  std::string extension = file.extension().string();
  for (char& ch : extension) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const bool binary = extension == ".glb";
  io::writeFileAtomically(file, [&](std::ostream& out) {
    tinygltf::TinyGLTF gltf;
    if (!gltf.WriteGltfSceneToStream(&model, out, !binary, binary))
      throw Error(file.string() + ": tinygltf could not serialize the model");
  });
}

CharacterWriterInfo GltfWriter::info() {
  CharacterWriterInfo info;
  info.name = "gltf";
  info.description = "glTF 2.0 (.glb, or .gltf with an embedded buffer): skinned rig or baked morph targets";
  info.fileExtensions = {".glb", ".gltf"};
  info.create = [](const ParameterSet&) { return std::make_unique<GltfWriter>(); };
  return info;
}

}  // namespace skinning::plugins
