#include "gltf_test_models.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>

#include <Eigen/Geometry>

namespace skinning::gltf_test {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector4d axisAngle(const Eigen::Vector3d& axis, double degrees) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(degrees * kPi / 180.0, axis.normalized()));
  return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
}

std::vector<float> toFloats(const std::vector<Eigen::Vector3d>& v) {
  std::vector<float> out;
  for (const auto& x : v)
    for (int c = 0; c < 3; ++c) out.push_back(static_cast<float>(x(c)));
  return out;
}

std::vector<float> toFloats(const std::vector<Eigen::Vector4d>& v) {
  std::vector<float> out;
  for (const auto& x : v)
    for (int c = 0; c < 4; ++c) out.push_back(static_cast<float>(x(c)));
  return out;
}

// ---- Reading a model the simple way (the reference assumes a valid file) ----

int components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      throw std::runtime_error("reference: unsupported accessor type");
  }
}

// count x n values, row-major; integers normalized when the accessor says so.
std::vector<double> values(const tinygltf::Model& m, int index, int& n) {
  const tinygltf::Accessor& a = m.accessors.at(index);
  n = components(a.type);
  std::vector<double> out(a.count * n, 0.0);
  if (a.bufferView < 0) return out;
  const tinygltf::BufferView& view = m.bufferViews.at(a.bufferView);
  const unsigned char* base = m.buffers.at(view.buffer).data.data() + view.byteOffset + a.byteOffset;
  const int size = tinygltf::GetComponentSizeInBytes(a.componentType);
  const std::size_t stride = view.byteStride ? view.byteStride : static_cast<std::size_t>(size * n);
  for (std::size_t i = 0; i < a.count; ++i) {
    for (int c = 0; c < n; ++c) {
      const unsigned char* p = base + i * stride + c * size;
      double v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
          float f;
          std::memcpy(&f, p, 4);
          v = f;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = *p / (a.normalized ? 255.0 : 1.0);
          break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
          std::int8_t b;
          std::memcpy(&b, p, 1);
          v = a.normalized ? std::max(b / 127.0, -1.0) : b;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          std::uint16_t s;
          std::memcpy(&s, p, 2);
          v = s / (a.normalized ? 65535.0 : 1.0);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          std::int16_t s;
          std::memcpy(&s, p, 2);
          v = a.normalized ? std::max(s / 32767.0, -1.0) : s;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          std::uint32_t u;
          std::memcpy(&u, p, 4);
          v = u;
          break;
        }
        default:
          throw std::runtime_error("reference: unsupported component type");
      }
      out[i * n + c] = v;
    }
  }
  return out;
}

struct Trs {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  bool hasMatrix = false;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();

  Eigen::Matrix4d local() const {
    if (hasMatrix) return matrix;
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = r.normalized().toRotationMatrix() * s.asDiagonal();
    M.topRightCorner<3, 1>() = t;
    return M;
  }
};

Trs nodeTrs(const tinygltf::Node& node) {
  Trs x;
  if (node.matrix.size() == 16) {
    x.hasMatrix = true;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) x.matrix(r, c) = node.matrix[4 * c + r];
    return x;
  }
  if (node.translation.size() == 3)
    x.t = Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
  if (node.rotation.size() == 4)
    x.r = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
  if (node.scale.size() == 3) x.s = Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]);
  return x;
}

// One sampler evaluated at t, written from the glTF 2.0 specification (Appendix C).
std::vector<double> sample(const tinygltf::Model& m, const tinygltf::AnimationSampler& sampler, double t,
                           bool rotation) {
  int one = 0, n = 0;
  const std::vector<double> times = values(m, sampler.input, one);
  const std::vector<double> out = values(m, sampler.output, n);
  const bool cubic = sampler.interpolation == "CUBICSPLINE";
  const std::size_t keys = times.size();
  auto key = [&](std::size_t k, int part) {  // part: 0 in-tangent, 1 value, 2 out-tangent
    const std::size_t row = cubic ? 3 * k + part : k;
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(out.data() + row * n, n));
  };
  Eigen::VectorXd result;
  if (t <= times.front() || keys == 1) {
    result = key(0, 1);
  } else if (t >= times.back()) {
    result = key(keys - 1, 1);
  } else {
    std::size_t k = 0;
    while (!(times[k] <= t && t < times[k + 1])) ++k;
    const double dt = times[k + 1] - times[k];
    const double u = (t - times[k]) / dt;
    if (sampler.interpolation == "STEP") {
      result = key(k, 1);
    } else if (cubic) {
      const double u2 = u * u, u3 = u2 * u;
      result = (2 * u3 - 3 * u2 + 1) * key(k, 1) + dt * (u3 - 2 * u2 + u) * key(k, 2) +
               (-2 * u3 + 3 * u2) * key(k + 1, 1) + dt * (u3 - u2) * key(k + 1, 0);
      if (rotation) result.normalize();
    } else if (rotation) {
      const Eigen::Vector4d a = key(k, 1), b = key(k + 1, 1);
      const Eigen::Quaterniond qa(a(3), a(0), a(1), a(2)), qb(b(3), b(0), b(1), b(2));
      const Eigen::Quaterniond q = qa.normalized().slerp(u, qb.normalized());  // Eigen takes the shortest arc
      result = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
    } else {
      result = (1 - u) * key(k, 1) + u * key(k + 1, 1);
    }
  }
  return std::vector<double>(result.data(), result.data() + result.size());
}

}  // namespace

// ---- ModelBuilder ----

ModelBuilder::ModelBuilder() {
  model.buffers.emplace_back();
  model.asset.version = "2.0";
  model.asset.generator = "skinning gltf tests";
}

int ModelBuilder::accessor(const std::vector<unsigned char>& bytes, std::size_t count, int type, int componentType,
                           bool normalized) {
  std::vector<unsigned char>& data = model.buffers[0].data;
  while (data.size() % 4 != 0) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = bytes.size();
  data.insert(data.end(), bytes.begin(), bytes.end());
  model.bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
  a.componentType = componentType;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

int ModelBuilder::floats(const std::vector<float>& values, int type) {
  std::vector<unsigned char> bytes(values.size() * 4);
  std::memcpy(bytes.data(), values.data(), bytes.size());
  const int n = components(type);
  const int index = accessor(bytes, values.size() / n, type, TINYGLTF_COMPONENT_TYPE_FLOAT, false);
  // min/max as the specification requires for POSITION (harmless elsewhere).
  tinygltf::Accessor& a = model.accessors[index];
  a.minValues.assign(n, 1e300);
  a.maxValues.assign(n, -1e300);
  for (std::size_t i = 0; i < values.size(); ++i) {
    a.minValues[i % n] = std::min<double>(a.minValues[i % n], values[i]);
    a.maxValues[i % n] = std::max<double>(a.maxValues[i % n], values[i]);
  }
  return index;
}

int ModelBuilder::integers(const std::vector<unsigned>& values, int type, int componentType, bool normalized) {
  const int size = tinygltf::GetComponentSizeInBytes(componentType);
  std::vector<unsigned char> bytes(values.size() * size);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (size == 1) {
      bytes[i] = static_cast<unsigned char>(values[i]);
    } else if (size == 2) {
      const std::uint16_t v = static_cast<std::uint16_t>(values[i]);
      std::memcpy(bytes.data() + 2 * i, &v, 2);
    } else {
      const std::uint32_t v = values[i];
      std::memcpy(bytes.data() + 4 * i, &v, 4);
    }
  }
  const int n = components(type);
  return accessor(bytes, values.size() / n, type, componentType, normalized);
}

int ModelBuilder::node(const std::string& name, const Eigen::Vector3d& translation, const Eigen::Vector4d& rotationXyzw,
                       const Eigen::Vector3d& scale) {
  tinygltf::Node n;
  n.name = name;
  if (!translation.isZero()) n.translation = {translation.x(), translation.y(), translation.z()};
  if (rotationXyzw != Eigen::Vector4d(0, 0, 0, 1))
    n.rotation = {rotationXyzw(0), rotationXyzw(1), rotationXyzw(2), rotationXyzw(3)};
  if (scale != Eigen::Vector3d::Ones()) n.scale = {scale.x(), scale.y(), scale.z()};
  model.nodes.push_back(n);
  return static_cast<int>(model.nodes.size()) - 1;
}

// ---- The generated character ----

tinygltf::Model makeCharacter(const CharacterOptions& o) {
  ModelBuilder b;
  tinygltf::Model& m = b.model;
  const int armature = b.node("Armature", {0.5, 0, 0}, axisAngle({0, 0, 1}, 10));
  const int hip = b.node("hip", {0, 0.2, 0});
  const int offset = b.node("hip_offset", {0, 0.5, 0}, axisAngle({1, 0, 0}, 5));
  const int spine = b.node("spine", {0, 1.0, 0});
  const int twin = b.node("twin");
  const int head = b.node("head", {0, 1.5, 0});
  const int prop = b.node("prop", {2, 1, 0}, axisAngle({0, 1, 0}, 30));
  const int body = b.node("body", {10, 0, 0});
  m.nodes[armature].children = {hip, body};
  m.nodes[hip].children = {offset};
  m.nodes[offset].children = {spine};
  m.nodes[spine].children = {twin, head};
  m.nodes[body].mesh = 0;
  m.nodes[body].skin = 0;
  std::vector<int> joints = {hip, spine, twin, head, prop};
  int parentOfExtra = head;
  for (int e = 0; e < o.extraJoints; ++e) {
    const int x = b.node("extra " + std::to_string(e), {0, 0.05, 0});
    m.nodes[parentOfExtra].children.push_back(x);
    parentOfExtra = x;
    joints.push_back(x);
  }
  tinygltf::Scene scene;
  scene.nodes = {armature, prop};
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  // Rest globals (the bind pose) from the node TRS.
  std::vector<int> parent(m.nodes.size(), -1);
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    for (int c : m.nodes[n].children) parent[c] = static_cast<int>(n);
  std::function<Eigen::Matrix4d(int)> global = [&](int n) -> Eigen::Matrix4d {
    const Eigen::Matrix4d L = nodeTrs(m.nodes[n]).local();
    return parent[n] >= 0 ? Eigen::Matrix4d(global(parent[n]) * L) : L;
  };
  const Eigen::Matrix4d G = global(armature);

  // Tube in the Armature's frame, y from 0 to 4, mapped to bind space.
  const int R = o.rings, S = o.sides;
  const double height = 4.0;
  auto ringPoint = [&](int r, int s) {
    const double y = height * r / (R - 1), a = 2 * kPi * s / S;
    const Eigen::Vector4d p(0.5 * std::cos(a), y, 0.5 * std::sin(a), 1.0);
    return Eigen::Vector3d((G * p).head<3>());
  };
  // Weights of (hip, spine, twin, head, prop) at height y: hats over the joints' heights, twin taking a share of
  // spine on odd sides, summing to 1.
  auto weightsAt = [&](double y, int s) {
    std::array<double, 5> w{};
    const double hHip = 0.2, hSpine = 1.7, hHead = 3.2;
    if (y <= hHip) {
      w[0] = 1;
    } else if (y <= hSpine) {
      w[1] = (y - hHip) / (hSpine - hHip);
      w[0] = 1 - w[1];
    } else if (y <= hHead) {
      w[3] = (y - hSpine) / (hHead - hSpine);
      w[1] = 1 - w[3];
    } else {
      w[3] = 1;
    }
    if (s % 2 == 1) {
      w[2] = 0.25 * w[1];
      w[1] -= w[2];
    }
    return w;
  };

  tinygltf::Mesh mesh;
  mesh.name = "tube";
  const int split = R / 2;
  // Primitive 0: rings 0..split, TRIANGLES, UNSIGNED_SHORT indices, two weight sets.
  {
    std::vector<Eigen::Vector3d> V;
    std::vector<unsigned> joints0, joints1, weights1, index;
    std::vector<float> weights0;
    for (int r = 0; r <= split; ++r)
      for (int s = 0; s < S; ++s) {
        const int i = static_cast<int>(V.size());
        V.push_back(ringPoint(r, s));
        const auto w = weightsAt(height * r / (R - 1), s);
        const unsigned q = i % 3 == 0 ? 51 : 0;  // prop's weight q / 255 through the second set
        const double rest = 1.0 - q / 255.0;
        const double boost = o.unnormalized && i % 3 == 1 ? 1.25 : 1.0;
        joints0.insert(joints0.end(), {0, 1, 2, 3});
        for (int j = 0; j < 4; ++j) weights0.push_back(static_cast<float>(boost * rest * w[j]));
        joints1.insert(joints1.end(), {4, 0, 0, 0});
        weights1.insert(weights1.end(), {q, 0, 0, 0});
      }
    for (int r = 0; r < split; ++r)
      for (int s = 0; s < S; ++s) {
        const unsigned a = r * S + s, bb = r * S + (s + 1) % S, c = (r + 1) * S + (s + 1) % S, d = (r + 1) * S + s;
        index.insert(index.end(), {a, c, bb, a, d, c});
      }
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.attributes["POSITION"] = b.floats(toFloats(V), TINYGLTF_TYPE_VEC3);
    p.attributes["JOINTS_0"] = b.integers(joints0, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
    p.attributes["WEIGHTS_0"] = b.floats(weights0, TINYGLTF_TYPE_VEC4);
    p.attributes["JOINTS_1"] = b.integers(joints1, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    p.attributes["WEIGHTS_1"] =
        b.integers(weights1, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, /*normalized=*/true);
    p.indices = b.integers(index, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    mesh.primitives.push_back(p);
  }
  // Primitive 1: rings split..R-1 as one TRIANGLE_STRIP (bands joined by degenerate triangles), UNSIGNED_INT
  // indices, normalized UNSIGNED_SHORT weights summing to exactly 65535.
  {
    std::vector<Eigen::Vector3d> V;
    std::vector<unsigned> joints0, weights0, index;
    const int bands = R - 1 - split;
    for (int r = split; r < R; ++r)
      for (int s = 0; s < S; ++s) {
        V.push_back(ringPoint(r, s));
        const auto w = weightsAt(height * r / (R - 1), s);
        std::array<unsigned, 4> q{};
        unsigned sum = 0;
        for (int j = 0; j < 4; ++j) sum += q[j] = static_cast<unsigned>(std::floor(w[j] * 65535.0));
        q[static_cast<std::size_t>(std::max_element(w.begin(), w.begin() + 4) - w.begin())] += 65535 - sum;
        joints0.insert(joints0.end(), {0, 1, 2, 3});
        weights0.insert(weights0.end(), q.begin(), q.end());
      }
    for (int band = 0; band < bands; ++band) {
      std::vector<unsigned> run;
      for (int s = 0; s <= S; ++s) {  // wound like the TRIANGLES list (outward)
        run.push_back(band * S + s % S);
        run.push_back((band + 1) * S + s % S);
      }
      if (!index.empty()) {  // degenerate join: repeat the last index and the next run's first
        index.push_back(index.back());
        index.push_back(run.front());
      }
      index.insert(index.end(), run.begin(), run.end());
    }
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLE_STRIP;
    p.attributes["POSITION"] = b.floats(toFloats(V), TINYGLTF_TYPE_VEC3);
    p.attributes["JOINTS_0"] = b.integers(joints0, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    p.attributes["WEIGHTS_0"] =
        b.integers(weights0, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, /*normalized=*/true);
    p.indices = b.integers(index, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
    mesh.primitives.push_back(p);
  }
  // Primitive 2: the top cap as a non-indexed TRIANGLE_FAN, bound to the head only.
  {
    std::vector<Eigen::Vector3d> V;
    V.push_back((G * Eigen::Vector4d(0, height, 0, 1)).head<3>());
    for (int s = S; s >= 0; --s) V.push_back(ringPoint(R - 1, s % S));  // wound outward (+Y)
    std::vector<unsigned> joints0, weights0;
    for (std::size_t i = 0; i < V.size(); ++i) {
      joints0.insert(joints0.end(), {3, 0, 0, 0});
      weights0.insert(weights0.end(), {255, 0, 0, 0});
    }
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLE_FAN;
    p.attributes["POSITION"] = b.floats(toFloats(V), TINYGLTF_TYPE_VEC3);
    p.attributes["JOINTS_0"] = b.integers(joints0, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
    p.attributes["WEIGHTS_0"] =
        b.integers(weights0, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, /*normalized=*/true);
    mesh.primitives.push_back(p);
  }
  if (o.linePrimitive) {
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_LINE;
    p.attributes["POSITION"] =
        b.floats(toFloats(std::vector<Eigen::Vector3d>{ringPoint(0, 0), ringPoint(R - 1, 0)}), TINYGLTF_TYPE_VEC3);
    mesh.primitives.push_back(p);
  }
  m.meshes.push_back(mesh);

  tinygltf::Skin skin;
  skin.name = "rig";
  skin.joints = joints;
  skin.skeleton = hip;
  if (o.inverseBind) {
    std::vector<float> ibm;
    for (int j : joints) {
      const Eigen::Matrix4d inv = global(j).inverse();
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) ibm.push_back(static_cast<float>(inv(r, c)));
    }
    skin.inverseBindMatrices = b.floats(ibm, TINYGLTF_TYPE_MAT4);
  }
  m.skins.push_back(skin);

  if (!o.animations) return m;
  auto channel = [&](tinygltf::Animation& a, int node, const std::string& path, int input, int output,
                     const std::string& interpolation) {
    tinygltf::AnimationSampler s;
    s.input = input;
    s.output = output;
    s.interpolation = interpolation;
    a.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(a.samplers.size()) - 1;
    c.target_node = node;
    c.target_path = path;
    a.channels.push_back(c);
  };
  {
    tinygltf::Animation walk;
    walk.name = "walk";
    const int times = b.floats({0.0f, 0.5f, 1.25f}, TINYGLTF_TYPE_SCALAR);
    channel(walk, hip, "translation", times,
            b.floats(toFloats(std::vector<Eigen::Vector3d>{{0, 0.2, 0}, {0.3, 0.5, 0.1}, {-0.2, 0.3, 0}}),
                     TINYGLTF_TYPE_VEC3),
            "LINEAR");
    // CUBICSPLINE: in-tangent, value, out-tangent per key.
    const Eigen::Vector4d tangentA(0.1, -0.2, 0.05, 0.0), tangentB(-0.3, 0.1, 0.2, 0.1);
    channel(walk, spine, "rotation", times,
            b.floats(toFloats(std::vector<Eigen::Vector4d>{Eigen::Vector4d::Zero(), axisAngle({1, 0, 0}, 0), tangentA,
                                                           tangentB, axisAngle({0, 0, 1}, 40), tangentA, tangentA,
                                                           axisAngle({1, 0, 1}, -30), Eigen::Vector4d::Zero()}),
                     TINYGLTF_TYPE_VEC4),
            "CUBICSPLINE");
    channel(
        walk, head, "scale", times,
        b.floats(toFloats(std::vector<Eigen::Vector3d>{{1, 1, 1}, {1.5, 0.7, 1.2}, {0.8, 1.3, 1}}), TINYGLTF_TYPE_VEC3),
        "STEP");
    channel(walk, prop, "rotation", times,
            b.floats(toFloats(std::vector<Eigen::Vector4d>{axisAngle({0, 1, 0}, 30), axisAngle({0, 1, 0}, 90),
                                                           axisAngle({1, 0, 0}, 45)}),
                     TINYGLTF_TYPE_VEC4),
            "STEP");
    // The second key is stored with the opposite sign: LINEAR must still take the shortest arc.
    channel(walk, armature, "rotation", times,
            b.floats(toFloats(std::vector<Eigen::Vector4d>{axisAngle({0, 0, 1}, 10), -axisAngle({0, 0, 1}, -20),
                                                           axisAngle({0, 0, 1}, 35)}),
                     TINYGLTF_TYPE_VEC4),
            "LINEAR");
    m.animations.push_back(walk);
  }
  {
    tinygltf::Animation second;  // unnamed: read as "animation 1"
    const int times = b.floats({0.2f, 0.7f, 1.0f}, TINYGLTF_TYPE_SCALAR);
    channel(second, head, "scale", times,
            b.floats(toFloats(std::vector<Eigen::Vector3d>{{1, 1, 1}, {2, 0.5, 1}, {1, 1, 1}}), TINYGLTF_TYPE_VEC3),
            "LINEAR");
    // Rotation keys as normalized SHORT (allowed for rotations by the specification).
    std::vector<unsigned> shorts;
    for (const Eigen::Vector4d& q : {axisAngle({0, 0, 1}, 0), axisAngle({0, 0, 1}, 50), axisAngle({1, 0, 0}, 20)})
      for (int c = 0; c < 4; ++c)
        shorts.push_back(
            static_cast<unsigned>(static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(q(c) * 32767.0)))));
    channel(second, head, "rotation", times,
            b.integers(shorts, TINYGLTF_TYPE_VEC4, TINYGLTF_COMPONENT_TYPE_SHORT, /*normalized=*/true), "LINEAR");
    channel(second, twin, "rotation", times,
            b.floats(toFloats(std::vector<Eigen::Vector4d>{axisAngle({1, 0, 0}, 0), axisAngle({1, 0, 0}, 60),
                                                           axisAngle({0, 1, 0}, 30)}),
                     TINYGLTF_TYPE_VEC4),
            "LINEAR");
    channel(second, body, "weights", times, b.floats({0.0f, 1.0f, 0.0f}, TINYGLTF_TYPE_SCALAR), "LINEAR");
    m.animations.push_back(second);
  }
  return m;
}

std::filesystem::path write(const tinygltf::Model& model, const std::filesystem::path& dir, const std::string& stem,
                            Container container) {
  tinygltf::Model copy = model;
  tinygltf::TinyGLTF writer;
  std::filesystem::create_directories(dir);
  std::filesystem::path file = dir / (stem + (container == Container::kGlb ? ".glb" : ".gltf"));
  bool ok = false;
  if (container == Container::kGltfExternal) {
    for (std::size_t i = 0; i < copy.buffers.size(); ++i)
      copy.buffers[i].uri = stem + (i == 0 ? "" : std::to_string(i)) + ".bin";
    ok = writer.WriteGltfSceneToFile(&copy, file.string(), false, false, true, false);
  } else if (container == Container::kGltfEmbedded) {
    for (auto& buffer : copy.buffers) buffer.uri.clear();
    ok = writer.WriteGltfSceneToFile(&copy, file.string(), true, true, true, false);
  } else {
    for (auto& buffer : copy.buffers) buffer.uri.clear();
    ok = writer.WriteGltfSceneToFile(&copy, file.string(), true, true, false, true);
  }
  if (!ok) throw std::runtime_error("tinygltf could not write " + file.string());
  return file;
}

tinygltf::Model loadModel(const std::filesystem::path& file) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = file.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                                             : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
  if (!ok) throw std::runtime_error("reference could not load " + file.string() + ": " + err);
  return model;
}

double firstKeyTime(const tinygltf::Model& m, int animation) {
  double first = 0;
  bool any = false;
  const tinygltf::Animation& a = m.animations.at(animation);
  for (const auto& c : a.channels) {
    if (c.target_path != "translation" && c.target_path != "rotation" && c.target_path != "scale") continue;
    int n = 0;
    const double t = values(m, a.samplers.at(c.sampler).input, n).front();
    first = any ? std::min(first, t) : t;
    any = true;
  }
  return first;
}

SpecSkinning specSkinning(const tinygltf::Model& m, int animation, double fileSeconds, bool normalizeWeights) {
  const int N = static_cast<int>(m.nodes.size());
  std::vector<int> parent(N, -1);
  for (int n = 0; n < N; ++n)
    for (int c : m.nodes[n].children) parent[c] = n;
  std::vector<Trs> local(N);
  for (int n = 0; n < N; ++n) local[n] = nodeTrs(m.nodes[n]);
  if (animation >= 0) {
    const tinygltf::Animation& a = m.animations.at(animation);
    for (const auto& c : a.channels) {
      const bool rotation = c.target_path == "rotation";
      if (c.target_path != "translation" && !rotation && c.target_path != "scale") continue;
      const std::vector<double> v = sample(m, a.samplers.at(c.sampler), fileSeconds, rotation);
      Trs& x = local[c.target_node];
      if (x.hasMatrix) throw std::runtime_error("reference: animated node with a matrix");
      if (c.target_path == "translation") x.t = Eigen::Vector3d(v[0], v[1], v[2]);
      if (rotation) x.r = Eigen::Quaterniond(v[3], v[0], v[1], v[2]);
      if (c.target_path == "scale") x.s = Eigen::Vector3d(v[0], v[1], v[2]);
    }
  }
  std::vector<Eigen::Matrix4d> global(N);
  std::vector<bool> done(N, false);
  std::function<const Eigen::Matrix4d&(int)> globalOf = [&](int n) -> const Eigen::Matrix4d& {
    if (!done[n]) {
      global[n] = parent[n] >= 0 ? Eigen::Matrix4d(globalOf(parent[n]) * local[n].local()) : local[n].local();
      done[n] = true;
    }
    return global[n];
  };

  // Skins in the order their first mesh node appears; bones: the union of their joints, in first appearance.
  std::vector<int> skinOrder;
  for (const auto& node : m.nodes)
    if (node.mesh >= 0 && node.skin >= 0 && std::find(skinOrder.begin(), skinOrder.end(), node.skin) == skinOrder.end())
      skinOrder.push_back(node.skin);
  if (skinOrder.empty()) throw std::runtime_error("reference: no skinned mesh");
  SpecSkinning out;
  std::vector<int> boneOf(N, -1);
  for (int s : skinOrder)
    for (int j : m.skins[s].joints)
      if (boneOf[j] < 0) {
        boneOf[j] = static_cast<int>(out.bones.size());
        out.bones.push_back(j);
      }
  const int B = static_cast<int>(out.bones.size());
  // The glTF skinning matrices G_j * IBM_j of every joint of a skin, in the skin's own mesh space.
  auto skinMatrices = [&](int s) {
    const tinygltf::Skin& skin = m.skins[s];
    const int K = static_cast<int>(skin.joints.size());
    std::vector<Eigen::Matrix4d> M(K);
    std::vector<double> ibm;
    int sixteen = 0;
    if (skin.inverseBindMatrices >= 0) ibm = values(m, skin.inverseBindMatrices, sixteen);
    for (int j = 0; j < K; ++j) {
      Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
      if (!ibm.empty())
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 4; ++r) inv(r, c) = ibm[16 * j + 4 * c + r];
      M[j] = globalOf(skin.joints[j]) * inv;
    }
    return M;
  };

  // Mesh nodes in node order: a skinned node's mesh once per (mesh, skin), posed by the specification's formula in
  // its skin's mesh space; a mesh node without a skin below a joint (or on one) at its node's global transform
  // G_n(t) (glTF draws it there), with weight 1 on that joint; other meshes without a skin are not the character's.
  std::vector<Eigen::Vector3d> rest, posed;
  std::vector<Eigen::VectorXd> weights;
  std::vector<std::pair<int, int>> seen;
  for (int n = 0; n < N; ++n) {
    const tinygltf::Node& node = m.nodes[n];
    if (node.mesh < 0) continue;
    int joint = -1;
    std::vector<Eigen::Matrix4d> M;
    if (node.skin >= 0) {
      if (std::find(seen.begin(), seen.end(), std::make_pair(node.mesh, node.skin)) != seen.end()) continue;
      seen.emplace_back(node.mesh, node.skin);
      M = skinMatrices(node.skin);
    } else {
      for (joint = n; joint >= 0 && boneOf[joint] < 0;) joint = parent[joint];
      if (joint < 0) continue;
    }
    for (const auto& p : m.meshes[node.mesh].primitives) {
      const int mode = p.mode < 0 ? 4 : p.mode;
      if (mode < 4) continue;
      int n3 = 0;
      const std::vector<double> pos = values(m, p.attributes.at("POSITION"), n3);
      const std::size_t first = rest.size(), count = pos.size() / 3;
      for (std::size_t i = 0; i < count; ++i) {
        rest.emplace_back(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
        weights.push_back(Eigen::VectorXd::Zero(B));
      }
      if (node.skin < 0) {
        for (std::size_t i = 0; i < count; ++i) {
          weights[first + i](boneOf[joint]) = 1;
          posed.push_back((globalOf(n) * rest[first + i].homogeneous()).head<3>());
        }
        continue;
      }
      const std::vector<int>& joints = m.skins[node.skin].joints;
      std::vector<Eigen::VectorXd> own(count, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints.size())));
      for (int set = 0; p.attributes.count("JOINTS_" + std::to_string(set)); ++set) {
        int four = 0;
        const std::vector<double> J = values(m, p.attributes.at("JOINTS_" + std::to_string(set)), four);
        const std::vector<double> W = values(m, p.attributes.at("WEIGHTS_" + std::to_string(set)), four);
        for (std::size_t i = 0; i < count; ++i)
          for (int c = 0; c < 4; ++c) own[i](static_cast<int>(J[4 * i + c])) += W[4 * i + c];
      }
      for (std::size_t i = 0; i < count; ++i) {
        const double sum = normalizeWeights ? own[i].sum() : 1.0;
        Eigen::Vector4d x = Eigen::Vector4d::Zero();
        for (Eigen::Index k = 0; k < own[i].size(); ++k) {
          if (own[i](k) == 0) continue;
          x += own[i](k) / sum * (M[k] * rest[first + i].homogeneous());
          weights[first + i](boneOf[joints[k]]) += own[i](k);
        }
        posed.push_back(x.head<3>());
      }
    }
  }
  const Eigen::Index V = static_cast<Eigen::Index>(rest.size());
  out.restPositions.resize(V, 3);
  out.weights.resize(V, B);
  out.posed.resize(V, 3);
  for (Eigen::Index i = 0; i < V; ++i) {
    out.restPositions.row(i) = rest[i].transpose();
    out.weights.row(i) = weights[i].transpose();
    out.posed.row(i) = posed[i].transpose();
  }
  return out;
}

Eigen::Matrix4d restGlobal(const tinygltf::Model& m, int node) {
  std::vector<int> parent(m.nodes.size(), -1);
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
    for (int c : m.nodes[n].children) parent[c] = static_cast<int>(n);
  Eigen::Matrix4d G = Eigen::Matrix4d::Identity();
  for (int n = node; n >= 0; n = parent[n]) G = nodeTrs(m.nodes[n]).local() * G;
  return G;
}

int addSkin(ModelBuilder& b, const std::string& name, const std::vector<int>& joints,
            const std::vector<Eigen::Matrix4d>& inverseBind) {
  std::vector<float> ibm;
  for (const Eigen::Matrix4d& inv : inverseBind)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) ibm.push_back(static_cast<float>(inv(r, c)));
  tinygltf::Skin skin;
  skin.name = name;
  skin.joints = joints;
  skin.inverseBindMatrices = b.floats(ibm, TINYGLTF_TYPE_MAT4);
  b.model.skins.push_back(skin);
  return static_cast<int>(b.model.skins.size()) - 1;
}

int addBox(ModelBuilder& b, const std::string& name, const Eigen::Vector3d& center, double size) {
  std::vector<Eigen::Vector3d> V;
  for (int i = 0; i < 8; ++i)
    V.push_back(center + 0.5 * size * Eigen::Vector3d(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  const std::vector<unsigned> index = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                                       2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  p.attributes["POSITION"] = b.floats(toFloats(V), TINYGLTF_TYPE_VEC3);
  p.indices = b.integers(index, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(p);
  b.model.meshes.push_back(mesh);
  return static_cast<int>(b.model.meshes.size()) - 1;
}

void transformPositions(ModelBuilder& b, int mesh, const Eigen::Matrix4d& M) {
  for (auto& p : b.model.meshes.at(mesh).primitives) {
    int n = 0;
    const std::vector<double> pos = values(b.model, p.attributes.at("POSITION"), n);
    std::vector<Eigen::Vector3d> moved;
    for (std::size_t i = 0; i + 2 < pos.size(); i += 3)
      moved.push_back((M * Eigen::Vector4d(pos[i], pos[i + 1], pos[i + 2], 1)).head<3>());
    p.attributes["POSITION"] = b.floats(toFloats(moved), TINYGLTF_TYPE_VEC3);
  }
}

std::vector<Eigen::Matrix4d> inverseBindMatrices(const tinygltf::Model& m, int skin) {
  const tinygltf::Skin& s = m.skins.at(skin);
  int sixteen = 0;
  const std::vector<double> ibm = values(m, s.inverseBindMatrices, sixteen);
  std::vector<Eigen::Matrix4d> out(s.joints.size());
  for (std::size_t j = 0; j < out.size(); ++j)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) out[j](r, c) = ibm[16 * j + 4 * c + r];
  return out;
}

}  // namespace skinning::gltf_test
