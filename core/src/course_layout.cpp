#include "skinning/course_layout.h"

#include "skinning/error.h"
#include "skinning/metrics.h"

namespace skinning {
namespace {

// Bones the layout keeps: all but the weightless roots with exactly one child
// (repeatedly: a hip under two helper joints). Only for imported characters with
// weights (without weights nothing says a bone moves nothing).
std::vector<int> keptBonesOf(const Character& c) {
  const int K = c.skeleton.boneCount();
  std::vector<int> kept(K);
  for (int b = 0; b < K; ++b) kept[b] = b;
  if (c.clips.empty() || !c.weights || c.skeleton.roots().size() != 1) return kept;
  std::vector<std::vector<int>> children(K);
  for (int b = 0; b < K; ++b)
    if (c.skeleton.parent(b) >= 0) children[c.skeleton.parent(b)].push_back(b);
  std::vector<bool> folded(K, false);
  for (int root = c.skeleton.primaryRoot(); children[root].size() == 1 && c.weights->col(root).isZero(0);
       root = children[root].front())
    folded[root] = true;
  kept.clear();
  for (int b = 0; b < K; ++b)
    if (!folded[b]) kept.push_back(b);
  return kept;
}

// The character with only the `kept` bones (a folded root's child becomes the
// root): skeleton, weights, names and handles follow.
Character withBones(const Character& c, const std::vector<int>& kept, Eigen::VectorXi* handles) {
  const int K = c.skeleton.boneCount(), k = static_cast<int>(kept.size());
  if (k == K) return c;
  std::vector<int> index(K, -1);
  for (int i = 0; i < k; ++i) index[kept[i]] = i;
  Eigen::MatrixXd heads(k, 3), tails(k, 3);
  std::vector<Eigen::Vector2i> edges;
  for (int i = 0; i < k; ++i) {
    heads.row(i) = c.skeleton.heads().row(kept[i]);
    tails.row(i) = c.skeleton.tails().row(kept[i]);
    const int p = c.skeleton.parent(kept[i]);
    if (p >= 0 && index[p] >= 0) edges.emplace_back(index[p], i);
  }
  Eigen::MatrixXi E(static_cast<Eigen::Index>(edges.size()), 2);
  for (std::size_t e = 0; e < edges.size(); ++e) E.row(static_cast<Eigen::Index>(e)) = edges[e].transpose();
  Character out = c;
  out.skeleton = Skeleton(heads, tails, E);
  Eigen::MatrixXd W(c.mesh.vertexCount(), k);
  for (int i = 0; i < k; ++i) W.col(i) = c.weights->col(kept[i]);
  out.weights = W;
  if (!c.boneNames.empty()) {
    out.boneNames.clear();
    for (int b : kept) out.boneNames.push_back(c.boneNames[static_cast<std::size_t>(b)]);
  }
  if (handles)
    for (Eigen::Index v = 0; v < handles->size(); ++v) (*handles)(v) = (*handles)(v) >= 0 ? index[(*handles)(v)] : -1;
  return out;
}

}  // namespace

CourseLayout courseLayout(const Character& source, const std::vector<double>& times, Eigen::VectorXi* handles) {
  if (!source.animation) throw Error("course layout: the character has no animation");
  if (times.empty()) throw Error("course layout: no frame times");
  CourseLayout out;
  out.keptBones = keptBonesOf(source);
  out.character = withBones(source, out.keptBones, handles);
  Character& c = out.character;
  const std::vector<int>& kept = out.keptBones;
  const double duration = source.animation->defaultDuration();
  const long long L = static_cast<long long>(times.size());
  const int K = c.skeleton.boneCount();
  const int root = c.skeleton.primaryRoot();
  out.rotations.resize(K * L, 4);
  out.rootPositions.resize(L, 3);
  out.times.resize(L, 1);
  const double tolerance = 1e-6 * boundingBoxDiagonal(c.mesh.V);  // float32 noise of imported files
  std::vector<Eigen::Quaterniond> rotations;
  Eigen::MatrixXd world(L, 3);
  for (long long l = 0; l < L; ++l) {
    const double t = times[static_cast<std::size_t>(l)];
    out.times(l, 0) = t;
    const PoseParameters exactParameters = source.animation->sample(t, duration);
    const SkeletonPose exact = forwardKinematics(source.skeleton, exactParameters);
    if (exactParameters.hasStretch(1e-6)) out.lostWhat.insert("joints scale");
    // The course pose from the exact rigid world rotations of the kept bones.
    PoseParameters course = PoseParameters::rest(K);
    for (int i = 0; i < K; ++i) {
      const int p = c.skeleton.parent(i);
      const Eigen::Quaterniond& R = exact.bones[kept[i]].rotation;
      course.local[i] = p >= 0 ? (exact.bones[kept[p]].rotation.conjugate() * R).normalized() : R;
      out.rotations.row(l * K + i) = quaternionToXYZW(course.local[i]).transpose();
      rotations.push_back(course.local[i]);
    }
    const Eigen::Vector3d head = c.skeleton.heads().row(root).transpose();
    course.worldTranslation = exact.bones[kept[root]].apply(head) - head;
    out.rootPositions.row(l) = (head + course.worldTranslation).transpose();
    world.row(l) = course.worldTranslation.transpose();
    Eigen::MatrixXd exactHeads, exactTails, heads, tails;
    posedBones(source.skeleton, exact, exactHeads, exactTails);
    posedBones(c.skeleton, forwardKinematics(c.skeleton, course), heads, tails);
    for (int i = 0; i < K; ++i) {
      const double d =
          std::max((heads.row(i) - exactHeads.row(kept[i])).norm(), (tails.row(i) - exactTails.row(kept[i])).norm());
      if (d > tolerance)
        out.lostWhat.insert(c.skeleton.parent(i) < 0 && i != root
                                ? "roots other than bone " + std::to_string(root) + " move"
                                : "joints translate");
      out.lost = std::max(out.lost, d);
    }
  }
  if (out.lost <= tolerance) out.lostWhat.clear();
  c.clips.clear();
  c.animationChoice.clear();
  c.parts.clear();
  c.animation = Animation(std::make_shared<KeyframeClip>(K, std::move(rotations), world, times));
  return out;
}

}  // namespace skinning
