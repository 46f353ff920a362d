#include "skinning/animation.h"

#include <algorithm>
#include <cmath>

#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/number_parsing.h"

namespace skinning {
namespace {

std::vector<Eigen::Quaterniond> quaternionRows(const std::filesystem::path& path, const Eigen::MatrixXd& Q) {
  std::vector<Eigen::Quaterniond> result(static_cast<std::size_t>(Q.rows()));
  int nonUnit = 0;
  double smallest = 1.0, largest = 1.0;
  for (Eigen::Index r = 0; r < Q.rows(); ++r) {
    bool unit = true;
    const Eigen::Quaterniond q = quaternionFromXYZW(Q.row(r).transpose());
    result[r] = normalizedOrThrow(q, path.string() + ": row " + std::to_string(r), &unit);
    if (!unit) {
      ++nonUnit;
      smallest = std::min(smallest, q.norm());
      largest = std::max(largest, q.norm());
    }
  }
  if (nonUnit > 0)
    warn(path.string() + ": " + std::to_string(nonUnit) + " of " + std::to_string(Q.rows()) +
         " quaternions were not unit (norms " + std::to_string(smallest) + " to " + std::to_string(largest) +
         ") and were normalized");
  return result;
}

// Reference frames l0 and l0 + 1 blended at s in [0, 1]: shortest-arc SLERP per
// bone, linear world translation (K rotations per frame, frame-major).
PoseParameters blendFrames(const std::vector<Eigen::Quaterniond>& rotations, const Eigen::MatrixXd& world, int K,
                           int l0, double s) {
  PoseParameters p;
  p.local.resize(static_cast<std::size_t>(K));
  const std::size_t a = static_cast<std::size_t>(l0) * K, b = a + K;
  for (int k = 0; k < K; ++k) p.local[k] = slerpShortest(rotations[a + k], rotations[b + k], s);
  p.worldTranslation = ((1 - s) * world.row(l0) + s * world.row(l0 + 1)).transpose();
  return p;
}

}  // namespace

KeyframeClip::KeyframeClip(int boneCount, std::vector<Eigen::Quaterniond> rotations, Eigen::MatrixXd worldTranslations,
                           std::vector<double> times)
    : boneCount_(boneCount),
      rotations_(std::move(rotations)),
      worldTranslations_(std::move(worldTranslations)),
      times_(std::move(times)) {
  const std::size_t L = times_.size();
  if (boneCount_ <= 0 || L == 0 || rotations_.size() != L * static_cast<std::size_t>(boneCount_))
    throw Error("key frames: " + std::to_string(rotations_.size()) + " rotations for " + std::to_string(L) +
                " key times and " + std::to_string(boneCount_) + " bones");
  if (worldTranslations_.rows() != static_cast<Eigen::Index>(L) || worldTranslations_.cols() != 3)
    throw Error("key frames: expected " + std::to_string(L) + " x 3 world translations");
  for (std::size_t l = 0; l < L; ++l) {
    if (!std::isfinite(times_[l])) throw Error("key frames: key time " + std::to_string(l) + " is not finite");
    if (l > 0 && !(times_[l] > times_[l - 1]))
      throw Error("key frames: key times are not strictly increasing at key " + std::to_string(l));
  }
  const double first = times_.front();
  for (double& t : times_) t -= first;
}

PoseParameters KeyframeClip::at(double seconds) const {
  const int L = static_cast<int>(times_.size());
  if (L == 1 || !(seconds > 0)) return blendFrames(rotations_, worldTranslations_, boneCount_, 0, 0.0);
  if (seconds >= times_.back()) return blendFrames(rotations_, worldTranslations_, boneCount_, L - 2, 1.0);
  const int l0 = static_cast<int>(std::upper_bound(times_.begin(), times_.end(), seconds) - times_.begin()) - 1;
  const double s = (seconds - times_[l0]) / (times_[l0 + 1] - times_[l0]);
  return blendFrames(rotations_, worldTranslations_, boneCount_, l0, s);
}

ClipSequence::ClipSequence(std::vector<std::shared_ptr<const PoseClip>> parts) : parts_(std::move(parts)) {
  if (parts_.empty()) throw Error("clip sequence: no clips");
  double start = 0;
  for (const auto& part : parts_) {
    if (!part) throw Error("clip sequence: a clip is missing");
    if (part->boneCount() != parts_.front()->boneCount())
      throw Error("clip sequence: clips for " + std::to_string(parts_.front()->boneCount()) + " and " +
                  std::to_string(part->boneCount()) + " bones");
    starts_.push_back(start);
    start += part->duration();
  }
}

std::vector<double> ClipSequence::keyTimes() const {
  std::vector<double> times;
  for (std::size_t i = 0; i < parts_.size(); ++i)
    for (double t : parts_[i]->keyTimes()) {
      const double at = starts_[i] + t;
      if (times.empty() || at > times.back()) times.push_back(at);
    }
  return times;
}

PoseParameters ClipSequence::at(double seconds) const {
  std::size_t i = static_cast<std::size_t>(std::upper_bound(starts_.begin(), starts_.end(), seconds) - starts_.begin());
  i = i == 0 ? 0 : i - 1;
  return parts_[i]->at(seconds - starts_[i]);
}

double ClipSequence::timePrecision() const {
  double precision = 0;
  for (const auto& part : parts_) precision = std::max(precision, part->timePrecision());
  return precision;
}

PoseParameters PoseParameters::rest(int boneCount) {
  PoseParameters p;
  p.local.assign(static_cast<std::size_t>(boneCount), Eigen::Quaterniond::Identity());
  return p;
}

bool PoseParameters::hasStretch(double tolerance) const {
  for (const auto& S : stretch)
    if ((S - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > tolerance) return true;
  return false;
}

SkeletonPose forwardKinematics(const Skeleton& skeleton, const PoseParameters& parameters) {
  const int K = skeleton.boneCount();
  if (static_cast<int>(parameters.local.size()) != K)
    throw Error("forward kinematics: pose has " + std::to_string(parameters.local.size()) + " rotations for " +
                std::to_string(K) + " bones");
  if (!parameters.translation.empty() && static_cast<int>(parameters.translation.size()) != K)
    throw Error("forward kinematics: pose has " + std::to_string(parameters.translation.size()) +
                " joint translations for " + std::to_string(K) + " bones");
  if (!parameters.stretch.empty() && static_cast<int>(parameters.stretch.size()) != K)
    throw Error("forward kinematics: pose has " + std::to_string(parameters.stretch.size()) + " joint stretches for " +
                std::to_string(K) + " bones");
  SkeletonPose pose;
  pose.parameters = parameters;
  pose.bones.resize(static_cast<std::size_t>(K));
  pose.affine.resize(static_cast<std::size_t>(K));
  pose.stretched = parameters.hasStretch();
  // Relative to the object origin first; the world translation is added at the end.
  for (int b : skeleton.topologicalOrder()) {
    const Eigen::Vector3d head = skeleton.heads().row(b).transpose();
    const Eigen::Vector3d movedRestHead =
        parameters.translation.empty() ? head : Eigen::Vector3d(head + parameters.translation[b]);
    const int p = skeleton.parent(b);
    Eigen::Matrix<double, 3, 4>& X = pose.affine[b];
    RigidTransform& T = pose.bones[b];
    if (!pose.stretched) {
      // Rigid: the same arithmetic as the course's FK, so its results are unchanged.
      const Eigen::Quaterniond parentRotation = p >= 0 ? pose.bones[p].rotation : Eigen::Quaterniond::Identity();
      const Eigen::Vector3d movedHead = p >= 0 ? pose.bones[p].apply(movedRestHead) : movedRestHead;
      T.rotation = (parentRotation * parameters.local[b]).normalized();
      T.translation = movedHead - T.rotation * head;
      X.leftCols<3>() = T.rotation.toRotationMatrix();
      X.col(3) = T.translation;
      continue;
    }
    const Eigen::Matrix3d parentA =
        p >= 0 ? Eigen::Matrix3d(pose.affine[p].leftCols<3>()) : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d movedHead =
        p >= 0 ? Eigen::Vector3d(pose.affine[p].leftCols<3>() * movedRestHead + pose.affine[p].col(3)) : movedRestHead;
    const Eigen::Matrix3d S = parameters.stretch.empty() ? Eigen::Matrix3d::Identity() : parameters.stretch[b];
    const Eigen::Matrix3d A = parentA * parameters.local[b].toRotationMatrix() * S;
    X.leftCols<3>() = A;
    X.col(3) = movedHead - A * head;
    T.rotation = rotationOfPolarDecomposition(A);
    T.translation = movedHead - T.rotation * head;
  }
  for (int b = 0; b < K; ++b) {
    pose.bones[b].translation += parameters.worldTranslation;
    pose.affine[b].col(3) += parameters.worldTranslation;
  }
  return pose;
}

void StretchWarning::check(const SkeletonPose& pose, const std::string& deformer) {
  if (!pose.stretched || warned_) return;
  warned_ = true;
  warn(deformer +
       ": the pose scales some joints; this deformer follows only their rigid part (rotation and "
       "translation), linear blend skinning follows the full transform");
}

void posedBones(const Skeleton& skeleton, const SkeletonPose& pose, Eigen::MatrixXd& heads, Eigen::MatrixXd& tails) {
  const int K = skeleton.boneCount();
  heads.resize(K, 3);
  tails.resize(K, 3);
  for (int b = 0; b < K; ++b) {
    const auto& X = pose.affine[b];
    heads.row(b) = (X.leftCols<3>() * skeleton.heads().row(b).transpose() + X.col(3)).transpose();
    tails.row(b) = (X.leftCols<3>() * skeleton.tails().row(b).transpose() + X.col(3)).transpose();
  }
}

Mesh skeletonMesh(const Eigen::MatrixXd& heads, const Eigen::MatrixXd& tails, double radius, int sides) {
  const int K = static_cast<int>(heads.rows());
  const int rings = 6;  // latitude rings of each joint sphere
  const int sphereVerts = 2 + (rings - 1) * sides;
  const int sphereFaces = 2 * sides * (rings - 1);
  Mesh m;
  m.V.resize(K * (2 * sides + 2 * sphereVerts), 3);
  m.F.resize(K * (2 * sides + 2 * sphereFaces), 3);
  int v = 0, f = 0;
  auto sphere = [&](const Eigen::Vector3d& c, double r) {
    const int base = v;
    m.V.row(v++) = (c + Eigen::Vector3d(0, 0, r)).transpose();
    for (int i = 1; i < rings; ++i) {
      const double theta = M_PI * i / rings;
      for (int j = 0; j < sides; ++j) {
        const double phi = 2 * M_PI * j / sides;
        m.V.row(v++) =
            (c + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)))
                .transpose();
      }
    }
    const int south = v;
    m.V.row(v++) = (c - Eigen::Vector3d(0, 0, r)).transpose();
    auto ring = [&](int i, int j) { return base + 1 + (i - 1) * sides + (j % sides); };
    for (int j = 0; j < sides; ++j) m.F.row(f++) << base, ring(1, j), ring(1, j + 1);
    for (int i = 1; i + 1 < rings; ++i)
      for (int j = 0; j < sides; ++j) {
        m.F.row(f++) << ring(i, j), ring(i + 1, j), ring(i + 1, j + 1);
        m.F.row(f++) << ring(i, j), ring(i + 1, j + 1), ring(i, j + 1);
      }
    for (int j = 0; j < sides; ++j) m.F.row(f++) << south, ring(rings - 1, j + 1), ring(rings - 1, j);
  };
  for (int b = 0; b < K; ++b) {
    const Eigen::Vector3d h = heads.row(b).transpose(), t = tails.row(b).transpose();
    Eigen::Vector3d axis = t - h;
    const double length = axis.norm();
    axis = length > 0 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
    const int base = v;
    for (int end = 0; end < 2; ++end)
      for (int j = 0; j < sides; ++j) {
        const double phi = 2 * M_PI * j / sides;
        // Bones taper from head to tail, so their direction is visible.
        const double r = radius * (end == 0 ? 1.0 : 0.5);
        m.V.row(v++) = ((end == 0 ? h : t) + r * (std::cos(phi) * u + std::sin(phi) * w)).transpose();
      }
    for (int j = 0; j < sides; ++j) {
      const int a = base + j, b2 = base + (j + 1) % sides;
      m.F.row(f++) << a, b2, b2 + sides;
      m.F.row(f++) << a, b2 + sides, a + sides;
    }
    sphere(h, 1.6 * radius);
    sphere(t, 1.2 * radius);
  }
  return m;
}

Animation::Animation(int boneCount, std::vector<Eigen::Quaterniond> rotations, Eigen::MatrixXd worldTranslations)
    : boneCount_(boneCount), rotations_(std::move(rotations)), worldTranslations_(std::move(worldTranslations)) {
  if (boneCount_ <= 0) throw Error("animation: no bones");
  if (rotations_.empty() || rotations_.size() % boneCount_ != 0)
    throw Error("animation: " + std::to_string(rotations_.size()) + " rotations is not a positive multiple of " +
                std::to_string(boneCount_) + " bones");
  frameCount_ = static_cast<int>(rotations_.size()) / boneCount_;
  if (worldTranslations_.size() == 0) worldTranslations_ = Eigen::MatrixXd::Zero(frameCount_, 3);
  if (worldTranslations_.rows() != frameCount_ || worldTranslations_.cols() != 3)
    throw Error("animation: expected " + std::to_string(frameCount_) + " x 3 world translations");
}

PoseClip::~PoseClip() = default;

Animation::Animation(std::shared_ptr<const PoseClip> clip) : clip_(std::move(clip)) {
  if (!clip_) throw Error("animation: no clip");
  boneCount_ = clip_->boneCount();
  keyTimes_ = clip_->keyTimes();
  if (keyTimes_.empty()) keyTimes_ = {0.0};
  frameCount_ = static_cast<int>(keyTimes_.size());
  worldTranslations_ = Eigen::MatrixXd::Zero(frameCount_, 3);
  rotations_.reserve(static_cast<std::size_t>(frameCount_) * boneCount_);
  for (double t : keyTimes_) {
    const PoseParameters p = clip_->at(t);
    rotations_.insert(rotations_.end(), p.local.begin(), p.local.end());
  }
}

double Animation::defaultDuration() const {
  if (clip_) return clip_->duration() > 0 ? clip_->duration() : 2.0;
  return std::max(2.0, (frameCount_ - 1) / 30.0);
}

Animation Animation::load(const Skeleton& skeleton, const std::filesystem::path& posePath,
                          const std::filesystem::path& rootposPath, const std::filesystem::path& timesPath) {
  const int K = skeleton.boneCount();
  const Eigen::MatrixXd Q = io::readDmat(posePath);
  if (Q.cols() != 4)
    throw FileError(posePath.string(), 0, "expected 4 columns [x y z w], found " + std::to_string(Q.cols()));
  if (Q.rows() == 0 || Q.rows() % K != 0)
    throw FileError(posePath.string(), 0,
                    std::to_string(Q.rows()) + " rotations is not a positive multiple of the skeleton's " +
                        std::to_string(K) + " bones");
  const int L = static_cast<int>(Q.rows() / K);
  Eigen::MatrixXd world = Eigen::MatrixXd::Zero(L, 3);
  if (!rootposPath.empty()) {
    const Eigen::MatrixXd R = io::readDmat(rootposPath);
    io::expectShape(rootposPath, R.rows(), R.cols(), L, 3);
    if (!R.isZero(0.0)) world = R.rowwise() - skeleton.heads().row(skeleton.primaryRoot());
  }
  if (timesPath.empty()) return Animation(K, quaternionRows(posePath, Q), world);
  const Eigen::MatrixXd T = io::readDmat(timesPath);
  io::expectShape(timesPath, T.rows(), T.cols(), L, 1);
  std::vector<double> times(T.data(), T.data() + T.size());
  for (int l = 1; l < L; ++l)
    if (!(times[l] > times[l - 1]))
      throw FileError(timesPath.string(), 0,
                      "key times must increase, but key " + std::to_string(l) + " (" + io::exactText(times[l]) +
                          " s) is not after key " + std::to_string(l - 1) + " (" + io::exactText(times[l - 1]) + " s)");
  return Animation(std::make_shared<KeyframeClip>(K, quaternionRows(posePath, Q), world, std::move(times)));
}

PoseParameters Animation::frame(int l) const {
  if (clip_) return clip_->at(keyTimes_[static_cast<std::size_t>(l)]);
  PoseParameters p;
  p.local.assign(rotations_.begin() + static_cast<std::ptrdiff_t>(l) * boneCount_,
                 rotations_.begin() + static_cast<std::ptrdiff_t>(l + 1) * boneCount_);
  p.worldTranslation = worldTranslations_.row(l).transpose();
  return p;
}

PoseParameters Animation::sample(double t, double duration, bool loop) const {
  if (frameCount_ == 1 || !(duration > 0)) return frame(0);
  if (!std::isfinite(t)) throw Error("animation: sample time is not finite");
  if (loop) {
    t = std::fmod(t, duration);
    if (t < 0) t += duration;
  }
  t = std::clamp(t, 0.0, duration);
  if (clip_) return clip_->at(t * clip_->duration() / duration);
  const double position = t / duration * (frameCount_ - 1);
  const int l0 = std::min(static_cast<int>(std::floor(position)), frameCount_ - 2);
  return blendFrames(rotations_, worldTranslations_, boneCount_, l0, position - l0);
}

double Animation::timePrecision(double duration) const {
  if (!clip_ || !(clip_->duration() > 0)) return 0;
  return clip_->timePrecision() * duration / clip_->duration();
}

double Animation::durationForFrameRate(double rate) const {
  if (!(rate > 0)) throw Error("animation: reference frame rate must be positive");
  return (frameCount_ - 1) / rate;
}

PoseParameters loadPose(const Skeleton& skeleton, const std::filesystem::path& path) {
  const Eigen::MatrixXd Q = io::readDmat(path);
  io::expectShape(path, Q.rows(), Q.cols(), skeleton.boneCount(), 4);
  PoseParameters p;
  p.local = quaternionRows(path, Q);
  return p;
}

}  // namespace skinning
