#include "skinning/node_animation.h"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

#include "skinning/error.h"

namespace skinning {
namespace {

// The segment of `times` holding t and the position in it: t clamped to the
// first and last key (glTF: before the first key the first value holds).
struct Segment {
  std::size_t k = 0;   // key at or before t
  double s = 0;        // (t - t_k) / (t_k+1 - t_k), 0 at or beyond the ends
  double dt = 0;       // t_k+1 - t_k
  bool single = true;  // t at or outside the ends: value of key k
};

Segment locate(const std::vector<double>& times, double t) {
  Segment seg;
  if (times.size() < 2 || t <= times.front()) return seg;
  if (t >= times.back()) {
    seg.k = times.size() - 1;
    return seg;
  }
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  seg.k = static_cast<std::size_t>(it - times.begin()) - 1;
  seg.dt = times[seg.k + 1] - times[seg.k];
  seg.s = (t - times[seg.k]) / seg.dt;
  seg.single = false;
  return seg;
}

// Hermite basis of glTF's CUBICSPLINE: p = h00 v_k + h10 dt b_k + h01 v_k+1 + h11 dt a_k+1,
// with b_k the out-tangent of key k and a_k+1 the in-tangent of key k+1.
template <class V>
V hermite(const V& v0, const V& b0, const V& v1, const V& a1, double s, double dt) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * v0 + dt * (s3 - 2 * s2 + s) * b0 + (-2 * s3 + 3 * s2) * v1 + dt * (s3 - s2) * a1;
}

Eigen::Vector3d evaluate(const KeyTrack<Eigen::Vector3d>& track, double t) {
  const Segment seg = locate(track.times, t);
  const bool cubic = track.interpolation == Interpolation::CubicSpline;
  auto value = [&](std::size_t k) { return cubic ? track.values[3 * k + 1] : track.values[k]; };
  if (seg.single || track.interpolation == Interpolation::Step) return value(seg.k);
  if (!cubic) return (1 - seg.s) * value(seg.k) + seg.s * value(seg.k + 1);
  return hermite(value(seg.k), track.values[3 * seg.k + 2], value(seg.k + 1), track.values[3 * (seg.k + 1)], seg.s,
                 seg.dt);
}

Eigen::Quaterniond evaluate(const KeyTrack<Eigen::Quaterniond>& track, double t) {
  const Segment seg = locate(track.times, t);
  const bool cubic = track.interpolation == Interpolation::CubicSpline;
  auto value = [&](std::size_t k) { return cubic ? track.values[3 * k + 1] : track.values[k]; };
  if (seg.single || track.interpolation == Interpolation::Step) return value(seg.k).normalized();
  if (!cubic) return slerpShortest(value(seg.k).normalized(), value(seg.k + 1).normalized(), seg.s);
  // glTF: the spline runs on the quaternion's four coefficients, then normalizes.
  const Eigen::Vector4d q =
      hermite<Eigen::Vector4d>(value(seg.k).coeffs(), track.values[3 * seg.k + 2].coeffs(), value(seg.k + 1).coeffs(),
                               track.values[3 * (seg.k + 1)].coeffs(), seg.s, seg.dt);
  Eigen::Quaterniond result;
  result.coeffs() = q;
  if (!(result.norm() > 0)) throw Error("animation: cubic spline rotation of zero length");
  return result.normalized();
}

template <class T>
void checkTrack(const KeyTrack<T>& track, const std::string& what) {
  if (track.empty()) return;
  const std::size_t perKey = track.interpolation == Interpolation::CubicSpline ? 3 : 1;
  if (track.values.size() != perKey * track.times.size())
    throw Error(what + ": " + std::to_string(track.times.size()) + " key times but " +
                std::to_string(track.values.size()) + " values (" + std::to_string(perKey) + " per key expected)");
  for (std::size_t k = 0; k < track.times.size(); ++k) {
    if (!std::isfinite(track.times[k])) throw Error(what + ": key time " + std::to_string(k) + " is not finite");
    if (k > 0 && !(track.times[k] > track.times[k - 1]))
      throw Error(what + ": key times are not strictly increasing at key " + std::to_string(k));
  }
}

// The inverse of an affine 4 x 4 matrix; for a singular linear part (a parent
// scaled to zero, a common way to hide parts) the pseudo-inverse, which still
// makes X_parent o L_b = M_b: a child's motion lies in its parent's range.
Eigen::Matrix4d affineInverse(const Eigen::Matrix4d& M) {
  const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
  const double scale = std::max(A.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::Matrix3d inverse;
  if (std::abs(A.determinant()) > 1e-12 * scale * scale * scale)
    inverse = A.inverse();
  else
    inverse = A.completeOrthogonalDecomposition().pseudoInverse();
  Eigen::Matrix4d R = Eigen::Matrix4d::Identity();
  R.topLeftCorner<3, 3>() = inverse;
  R.topRightCorner<3, 1>() = -inverse * M.topRightCorner<3, 1>();
  return R;
}

}  // namespace

Eigen::Matrix4d NodeTransform::matrix() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
  M.topRightCorner<3, 1>() = translation;
  return M;
}

std::vector<NodeTracks> noTracks(std::size_t nodeCount) { return std::vector<NodeTracks>(nodeCount); }

NodeAnimation::NodeAnimation(NodeHierarchy nodes, std::vector<int> jointNodes, std::vector<Eigen::Matrix4d> inverseBind,
                             const Skeleton& skeleton, std::vector<NodeTracks> tracks, std::string name)
    : nodes_(std::move(nodes)),
      jointNodes_(std::move(jointNodes)),
      inverseBind_(std::move(inverseBind)),
      heads_(skeleton.heads()),
      tracks_(std::move(tracks)),
      name_(std::move(name)) {
  const std::size_t N = nodes_.parent.size();
  const std::size_t K = jointNodes_.size();
  if (nodes_.rest.size() != N)
    throw Error("node animation: " + std::to_string(N) + " parents but " + std::to_string(nodes_.rest.size()) +
                " rest transforms");
  if (tracks_.size() != N)
    throw Error("node animation: tracks for " + std::to_string(tracks_.size()) + " of " + std::to_string(N) + " nodes");
  if (inverseBind_.size() != K || static_cast<int>(K) != skeleton.boneCount())
    throw Error("node animation: " + std::to_string(K) + " joints, " + std::to_string(inverseBind_.size()) +
                " inverse bind matrices, " + std::to_string(skeleton.boneCount()) + " bones");
  for (int node : jointNodes_)
    if (node < 0 || static_cast<std::size_t>(node) >= N)
      throw Error("node animation: joint node " + std::to_string(node) + " outside 0.." + std::to_string(N - 1));
  boneParent_.assign(skeleton.parents().data(), skeleton.parents().data() + skeleton.parents().size());
  // Parents first; a node visited twice on its way up is a cycle.
  std::vector<int> state(N, 0);  // 0 new, 1 on the path, 2 done
  for (std::size_t start = 0; start < N; ++start) {
    std::vector<int> path;
    int n = static_cast<int>(start);
    while (n >= 0 && state[n] == 0) {
      if (nodes_.parent[n] >= static_cast<int>(N))
        throw Error("node animation: node " + std::to_string(n) + " has a parent outside the hierarchy");
      state[n] = 1;
      path.push_back(n);
      n = nodes_.parent[n];
    }
    if (n >= 0 && state[n] == 1)
      throw Error("node animation: the node hierarchy has a cycle at node " + std::to_string(n));
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      state[*it] = 2;
      order_.push_back(*it);
    }
  }
  bool any = false;
  for (std::size_t n = 0; n < N; ++n) {
    const std::string where =
        "node animation" + (name_.empty() ? "" : " '" + name_ + "'") + ", node " + std::to_string(n);
    checkTrack(tracks_[n].translation, where + " translation");
    checkTrack(tracks_[n].rotation, where + " rotation");
    checkTrack(tracks_[n].scale, where + " scale");
    for (const auto* times : {&tracks_[n].translation.times, &tracks_[n].rotation.times, &tracks_[n].scale.times}) {
      if (times->empty()) continue;
      start_ = any ? std::min(start_, times->front()) : times->front();
      end_ = any ? std::max(end_, times->back()) : times->back();
      any = true;
    }
  }
}

std::shared_ptr<NodeAnimation> NodeAnimation::combine(const std::vector<std::shared_ptr<const NodeAnimation>>& clips,
                                                      const Skeleton& skeleton, std::string name) {
  if (clips.empty()) throw Error("node animation: no clips to combine");
  const NodeAnimation& first = *clips.front();
  std::vector<NodeTracks> tracks = first.tracks_;
  for (std::size_t c = 1; c < clips.size(); ++c) {
    const NodeAnimation& other = *clips[c];
    if (other.tracks_.size() != tracks.size() || other.jointNodes_ != first.jointNodes_)
      throw Error("node animation: clip '" + other.name_ + "' animates another hierarchy than '" + first.name_ + "'");
    for (std::size_t n = 0; n < tracks.size(); ++n) {
      if (!other.tracks_[n].translation.empty()) tracks[n].translation = other.tracks_[n].translation;
      if (!other.tracks_[n].rotation.empty()) tracks[n].rotation = other.tracks_[n].rotation;
      if (!other.tracks_[n].scale.empty()) tracks[n].scale = other.tracks_[n].scale;
    }
  }
  return std::make_shared<NodeAnimation>(first.nodes_, first.jointNodes_, first.inverseBind_, skeleton,
                                         std::move(tracks), std::move(name));
}

std::vector<double> NodeAnimation::keyTimes() const {
  std::vector<double> times;
  for (const auto& t : tracks_)
    for (const auto* list : {&t.translation.times, &t.rotation.times, &t.scale.times})
      for (double x : *list) times.push_back(x - start_);
  std::sort(times.begin(), times.end());
  // Keys closer than a microsecond are one key.
  std::vector<double> unique;
  for (double x : times)
    if (unique.empty() || x - unique.back() > 1e-6) unique.push_back(x);
  if (unique.empty()) unique.push_back(0.0);
  return unique;
}

std::vector<NodeTransform> NodeAnimation::localTransforms(double fileSeconds) const {
  std::vector<NodeTransform> local = nodes_.rest;
  for (std::size_t n = 0; n < tracks_.size(); ++n) {
    const NodeTracks& t = tracks_[n];
    if (!t.translation.empty()) local[n].translation = evaluate(t.translation, fileSeconds);
    if (!t.rotation.empty()) local[n].rotation = evaluate(t.rotation, fileSeconds);
    if (!t.scale.empty()) local[n].scale = evaluate(t.scale, fileSeconds);
  }
  return local;
}

std::vector<Eigen::Matrix4d> NodeAnimation::skinningMatrices(double seconds) const {
  const std::vector<NodeTransform> local = localTransforms(start_ + std::clamp(seconds, 0.0, duration()));
  std::vector<Eigen::Matrix4d> global(local.size());
  for (int n : order_) {
    const int p = nodes_.parent[n];
    global[n] = p >= 0 ? Eigen::Matrix4d(global[p] * local[n].matrix()) : local[n].matrix();
  }
  std::vector<Eigen::Matrix4d> M(jointNodes_.size());
  for (std::size_t j = 0; j < jointNodes_.size(); ++j) M[j] = global[jointNodes_[j]] * inverseBind_[j];
  return M;
}

PoseParameters NodeAnimation::at(double seconds) const {
  const std::vector<Eigen::Matrix4d> M = skinningMatrices(seconds);
  const int K = boneCount();
  PoseParameters p;
  p.local.resize(K);
  p.translation.resize(K);
  p.stretch.resize(K);
  for (int b = 0; b < K; ++b) {
    const int parent = boneParent_[b];
    const Eigen::Matrix4d L = parent >= 0 ? Eigen::Matrix4d(affineInverse(M[parent]) * M[b]) : M[b];
    const Eigen::Matrix3d A = L.topLeftCorner<3, 3>();
    const Eigen::Vector3d h = heads_.row(b).transpose();
    p.local[b] = rotationOfPolarDecomposition(A);
    p.stretch[b] = p.local[b].toRotationMatrix().transpose() * A;
    p.translation[b] = A * h + L.topRightCorner<3, 1>() - h;
  }
  if (!p.hasStretch(1e-12)) p.stretch.clear();
  return p;
}

double NodeAnimation::timePrecision() const {
  const double largest = std::max(std::abs(start_), std::abs(end_));
  return std::max(1e-9, 1e-6 * largest);
}

std::string sharedTrack(const NodeAnimation& a, const NodeAnimation& b) {
  const std::size_t N = std::min(a.tracks().size(), b.tracks().size());
  for (std::size_t n = 0; n < N; ++n) {
    const NodeTracks &x = a.tracks()[n], &y = b.tracks()[n];
    const char* property = !x.translation.empty() && !y.translation.empty() ? "translation"
                           : !x.rotation.empty() && !y.rotation.empty()     ? "rotation"
                           : !x.scale.empty() && !y.scale.empty()           ? "scale"
                                                                            : nullptr;
    if (!property) continue;
    const std::string& name = n < a.nodes().names.size() ? a.nodes().names[n] : std::string();
    return std::string("the ") + property + " of node " + std::to_string(n) + (name.empty() ? "" : " ('" + name + "')");
  }
  return {};
}

}  // namespace skinning
