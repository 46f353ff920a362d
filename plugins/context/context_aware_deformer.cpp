#include "context_aware_deformer.h"

#include <chrono>
#include <cmath>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "skinning/geometry/simd.h"
#include "skinning/parallel.h"

namespace skinning::plugins {
namespace {

// Angle of the rotation between unit quaternions a and b (either sign), in [0, pi].
double geodesicAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond r = a.conjugate() * b;
  return 2.0 * std::atan2(r.vec().norm(), std::abs(r.w()));
}

// T = Q S with Q a rotation (det +1) and S = Q^T T symmetric.
void polarDecomposition(const Eigen::Matrix3d& T, Eigen::Matrix3d& Q, Eigen::Matrix3d& S) {
  Q = closestRotation(T);
  S = Q.transpose() * T;
  S = 0.5 * (S + S.transpose()).eval();
}

// Eq. (10) for every face: R(q_f) exp(sum_j a_j log Q_jf) (s0 I + sum_j a_j S_jf),
// s0 the rest pose's share. q: 4 per face (x y z w); L: 3 per face and example;
// S: 6 per face and example (xx yy zz xy xz yz); out: 9 per face (column-major).
//
// The exponential of the blended log-rotation (0, v) is (cos |v|, sin |v| v / |v|);
// for the small angles of nuance rotations (|v| < 0.25) from Taylor series in
// |v|^2, truncated below 1e-17 (no square root, sine or cosine), otherwise from
// quaternionExp().
SKINNING_SIMD_CLONES
void polarBlendKernel(Eigen::Index begin, Eigen::Index end, int J, const double* a, double s0, const double* q,
                      const double* L, const double* S, double* out) {
  // cos x = sum_k (-1)^k x^2k / (2k)!,  sin x / x = sum_k (-1)^k x^2k / (2k + 1)!
  static constexpr double cosine[8] = {1.0,         -1.0 / 2,       1.0 / 24,        -1.0 / 720,
                                       1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600, -1.0 / 87178291200};
  static constexpr double sinc[8] = {1.0,          -1.0 / 6,        1.0 / 120,        -1.0 / 5040,
                                     1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000};
  for (Eigen::Index f = begin; f < end; ++f) {
    const double* l = L + 3 * J * f;
    const double* st = S + 6 * J * f;
    double v[3] = {0, 0, 0};
    double m[6] = {s0, s0, s0, 0, 0, 0};
    for (int j = 0; j < J; ++j) {
      for (int c = 0; c < 3; ++c) v[c] += a[j] * l[3 * j + c];
      for (int c = 0; c < 6; ++c) m[c] += a[j] * st[6 * j + c];
    }
    const double x2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    double ew, es;  // exp = (ew, es v)
    if (x2 < 0.0625) {
      ew = cosine[7], es = sinc[7];
      for (int k = 6; k >= 0; --k) {
        ew = ew * x2 + cosine[k];
        es = es * x2 + sinc[k];
      }
    } else {
      const Eigen::Quaterniond e = quaternionExp(Eigen::Vector3d(v[0], v[1], v[2]));
      const double x = std::sqrt(x2);
      ew = e.w();
      es = e.vec().norm() / x;
    }
    // p = q_f * exp: Hamilton product of (qv, qw) and (es v, ew).
    const double* qf = q + 4 * f;
    const double ex = es * v[0], ey = es * v[1], ez = es * v[2];
    const double px = qf[3] * ex + qf[0] * ew + (qf[1] * ez - qf[2] * ey);
    const double py = qf[3] * ey + qf[1] * ew + (qf[2] * ex - qf[0] * ez);
    const double pz = qf[3] * ez + qf[2] * ew + (qf[0] * ey - qf[1] * ex);
    const double pw = qf[3] * ew - (qf[0] * ex + qf[1] * ey + qf[2] * ez);
    // R(p) for a unit p, then R * stretch (symmetric).
    const double xx = px * px, yy = py * py, zz = pz * pz;
    const double xy = px * py, xz = px * pz, yz = py * pz, wx = pw * px, wy = pw * py, wz = pw * pz;
    const double R[9] = {1 - 2 * (yy + zz), 2 * (xy + wz),     2 * (xz - wy),       // column 0
                         2 * (xy - wz),     1 - 2 * (xx + zz), 2 * (yz + wx),       // column 1
                         2 * (xz + wy),     2 * (yz - wx),     1 - 2 * (xx + yy)};  // column 2
    const double M[9] = {m[0], m[3], m[4], m[3], m[1], m[5], m[4], m[5], m[2]};     // column-major, symmetric
    double* o = out + 9 * f;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) o[3 * c + r] = R[r] * M[3 * c] + R[3 + r] * M[3 * c + 1] + R[6 + r] * M[3 * c + 2];
  }
}

// Eq. (9) for every face: R(q_f) (s0 I + sum_j a_j T_jf). T: 9 per face and
// example (column-major); out: 9 per face.
SKINNING_SIMD_CLONES
void linearBlendKernel(Eigen::Index begin, Eigen::Index end, int J, const double* a, double s0, const double* q,
                       const double* T, double* out) {
  for (Eigen::Index f = begin; f < end; ++f) {
    const double* t = T + 9 * J * f;
    double M[9] = {s0, 0, 0, 0, s0, 0, 0, 0, s0};
    for (int j = 0; j < J; ++j)
      for (int c = 0; c < 9; ++c) M[c] += a[j] * t[9 * j + c];
    const double* qf = q + 4 * f;
    const double px = qf[0], py = qf[1], pz = qf[2], pw = qf[3];
    const double xx = px * px, yy = py * py, zz = pz * pz;
    const double xy = px * py, xz = px * pz, yz = py * pz, wx = pw * px, wy = pw * py, wz = pw * pz;
    const double R[9] = {1 - 2 * (yy + zz), 2 * (xy + wz), 2 * (xz - wy), 2 * (xy - wz),    1 - 2 * (xx + zz),
                         2 * (yz + wx),     2 * (xz + wy), 2 * (yz - wx), 1 - 2 * (xx + yy)};
    double* o = out + 9 * f;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) o[3 * c + r] = R[r] * M[3 * c] + R[3 + r] * M[3 * c + 1] + R[6 + r] * M[3 * c + 2];
  }
}

}  // namespace

ContextAwareDeformer::ContextAwareDeformer(ContextOptions options) : options_(options) {
  if (options.width < 0 || !std::isfinite(options.width)) throw Error("context: kernel-width must be >= 0");
}

double ContextAwareDeformer::poseDistance(const SkeletonPose& a, const SkeletonPose& b) const {
  const std::size_t K = a.bones.size();
  double sum = 0;
  if (options_.distance == ContextOptions::Distance::AbsoluteGeodesic) {
    for (std::size_t k = 0; k < K; ++k) {
      const double theta = geodesicAngle(a.bones[k].rotation, b.bones[k].rotation);
      sum += theta * theta;
    }
    return std::sqrt(sum);
  }
  if (a.parameters.local.size() != K || b.parameters.local.size() != K)
    throw Error("context: the pose carries no relative rotations (SkeletonPose::parameters), which the '" +
                std::string(options_.distance == ContextOptions::Distance::Chordal ? "chordal" : "geodesic") +
                "' pose distance compares; use pose-distance=absolute-geodesic");
  for (std::size_t k = 0; k < K; ++k) {
    const Eigen::Vector4d p = a.parameters.local[k].coeffs(), q = b.parameters.local[k].coeffs();
    if (options_.distance == ContextOptions::Distance::Chordal) {
      sum += std::min((p - q).squaredNorm(), (p + q).squaredNorm());
    } else {
      const double theta = geodesicAngle(a.parameters.local[k], b.parameters.local[k]);
      sum += theta * theta;
    }
  }
  return std::sqrt(sum);
}

double ContextAwareDeformer::kernel(double r) const {
  const double s = r / width_;
  switch (options_.kernel) {
    case ContextOptions::Kernel::Gaussian:
      return std::exp(-s * s);
    case ContextOptions::Kernel::InverseMultiquadric:
      return 1.0 / std::sqrt(1.0 + s * s);
    case ContextOptions::Kernel::Multiquadric:
      return std::sqrt(1.0 + s * s);
    case ContextOptions::Kernel::Linear:
      return r;
  }
  return 0.0;
}

void ContextAwareDeformer::computeWeights(const SkeletonPose& pose, Eigen::VectorXd& all) const {
  const Eigen::Index n = static_cast<Eigen::Index>(centres_.size());
  Eigen::VectorXd phi(n);
  for (Eigen::Index t = 0; t < n; ++t) phi(t) = kernel(poseDistance(pose, centres_[t]));
  all.noalias() = rbfInverse_ * phi;
  const double sum = all.sum();
  // Eq. 8. A sum near zero (far from every example with a decaying kernel) has no
  // meaningful normalization: no example then (plain skinning).
  if (std::abs(sum) < 1e-12)
    all.setZero();
  else
    all /= sum;
}

Eigen::VectorXd ContextAwareDeformer::exampleWeightsAt(const SkeletonPose& pose) const {
  if (!bound_) throw Error("context: exampleWeightsAt() called before bind()");
  Eigen::VectorXd all;
  computeWeights(pose, all);
  return all.tail(all.size() - offset_);
}

void ContextAwareDeformer::bind(const BindInput& input, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  bound_ = deformed_ = false;
  const Eigen::Index n = input.rest.vertexCount();
  const int K = input.skeleton.boneCount();
  if (input.examples.empty())
    throw Error("context: needs example shapes with their poses (egJ.obj / egJ.dmat in the dataset folder)");
  for (const ExamplePose& e : input.examples) {
    if (e.V.rows() != n || e.V.cols() != 3)
      throw Error("context: example '" + e.name + "' has " + std::to_string(e.V.rows()) + " x " +
                  std::to_string(e.V.cols()) + " vertices, the rest mesh " + std::to_string(n) + " x 3");
    if (static_cast<int>(e.pose.local.size()) != K)
      throw Error("context: example '" + e.name + "' has a pose of " + std::to_string(e.pose.local.size()) +
                  " rotations for " + std::to_string(K) + " bones");
  }
  sparse_ = bindWeights(input.weights, n, input.skeleton, 0, "context");
  rest_ = input.rest;
  const int J = static_cast<int>(input.examples.size());

  // RBF centres and the interpolation matrix.
  centres_.clear();
  offset_ = options_.includeRest ? 1 : 0;
  if (options_.includeRest) centres_.push_back(forwardKinematics(input.skeleton, PoseParameters::rest(K)));
  for (const ExamplePose& e : input.examples) centres_.push_back(forwardKinematics(input.skeleton, e.pose));
  const Eigen::Index C = static_cast<Eigen::Index>(centres_.size());
  Eigen::MatrixXd D(C, C);
  double sum = 0;
  int pairs = 0;
  for (Eigen::Index i = 0; i < C; ++i)
    for (Eigen::Index t = 0; t < C; ++t) {
      D(i, t) = i == t ? 0.0 : poseDistance(centres_[i], centres_[t]);
      if (i < t) sum += D(i, t), ++pairs;
    }
  width_ = options_.width > 0 ? options_.width : (pairs > 0 && sum > 0 ? sum / pairs : 1.0);
  Eigen::MatrixXd Phi(C, C);
  for (Eigen::Index i = 0; i < C; ++i)
    for (Eigen::Index t = 0; t < C; ++t) Phi(i, t) = kernel(D(i, t));
  Eigen::FullPivLU<Eigen::MatrixXd> lu(Phi);
  if (!lu.isInvertible() || lu.rcond() < 1e-12)
    throw Error(
        "context: the RBF interpolation matrix is singular (two example poses coincide, or the kernel "
        "does not suit them); rcond " +
        std::to_string(lu.rcond()));
  rbfInverse_ = lu.inverse();

  // Per-vertex unposing (eq. 7's T^-1): the vertex mode's nuance, and the face
  // modes' centroid targets for loose parts.
  delta_.assign(static_cast<std::size_t>(J), Eigen::MatrixXd(n, 3));
  singular_ = 0;
  for (int j = 0; j < J; ++j) {
    if (progress && !progress(0.5 * j / J, "unposing the examples")) throw Cancelled();
    packBoneMatrices(centres_[offset_ + j].bones, bones_);
    const Eigen::MatrixXd& Vj = input.examples[j].V;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Matrix<double, 3, 4> A = blendedTransform(sparse_, bones_, i);
      const Eigen::Matrix3d M = A.leftCols<3>();
      const Eigen::Vector3d b = Vj.row(i).transpose() - A.col(3);
      Eigen::Vector3d unposed;
      if (std::abs(M.determinant()) > 1e-10) {
        unposed = M.inverse() * b;
      } else {  // a collapsed LBS transform: least-squares unposing
        unposed = M.completeOrthogonalDecomposition().solve(b);
        ++singular_;
      }
      delta_[j].row(i) = unposed.transpose() - rest_.V.row(i);
    }
  }
  if (singular_ > 0)
    warn("context: " + std::to_string(singular_) +
         " blended LBS transforms of the example poses were singular; those vertices were unposed in the "
         "least-squares sense");
  if (faceMode()) {
    bindFaceMode(input);
  } else {
    unposed_.resize(static_cast<std::size_t>(J));
    for (int j = 0; j < J; ++j) unposed_[j] = rest_.V + delta_[j];
    corrected_.resize(n, 3);
  }
  weights_.setZero(J);
  bound_ = true;

  // How well the examples are reproduced at their own poses.
  reproductionRms_ = reproductionMax_ = 0;
  const double diagonal = std::max(boundingBoxDiagonal(rest_.V), 1e-300);
  Eigen::MatrixXd V;
  for (int j = 0; j < J; ++j) {
    deform(centres_[offset_ + j], V);
    const Eigen::VectorXd d = (V - input.examples[j].V).rowwise().norm();
    reproductionRms_ = std::max(reproductionRms_, std::sqrt(d.squaredNorm() / static_cast<double>(n)) / diagonal);
    reproductionMax_ = std::max(reproductionMax_, d.maxCoeff() / diagonal);
  }
  deformed_ = false;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (progress) progress(1.0, "bound");
}

void ContextAwareDeformer::bindFaceMode(const BindInput& input) {
  const Eigen::Index n = rest_.vertexCount(), m = rest_.faceCount();
  const int J = static_cast<int>(input.examples.size());
  std::vector<int> fixed = rootHandleVertices(input.skeleton, input.handles, n, "context", &fixedBone_);
  blender_.bind(rest_.F, sparse_);
  stitching_.bind(rest_, fixed);
  centroids_.bind(stitching_.looseComponents(), sparse_, rest_.V);
  for (int j = 0; j < J; ++j) centroids_.addDisplacement(delta_[j]);
  const auto& loose = stitching_.looseComponents();

  const bool polar = options_.mode == ContextOptions::Mode::FacePolar;
  if (polar) {
    logRotations_.assign(3 * static_cast<std::size_t>(m * J), 0.0);
    stretches_.assign(6 * static_cast<std::size_t>(m * J), 0.0);
  } else {
    gradients_.assign(9 * static_cast<std::size_t>(m * J), 0.0);
  }
  fixedDelta_.assign(static_cast<std::size_t>(J), Eigen::MatrixXd(fixed.size(), 3));
  unposed_.resize(static_cast<std::size_t>(J));
  targets_.assign(static_cast<std::size_t>(m), Eigen::Matrix3d::Identity());
  fixedPositions_.resize(static_cast<Eigen::Index>(fixed.size()), 3);
  std::vector<Eigen::Matrix3d> exampleGradients;
  unposingResidual_ = 0;
  for (int j = 0; j < J; ++j) {
    const SkeletonPose& Pj = centres_[offset_ + j];
    const Eigen::MatrixXd& Vj = input.examples[j].V;
    // Per face: the example's gradient with the blended face rotation taken out.
    blender_.blend(Pj.bones, faceRotations_);
    faceDeformationGradients(rest_, Vj, exampleGradients);
    for (Eigen::Index f = 0; f < m; ++f)
      targets_[f] = faceRotations_[f].toRotationMatrix().transpose() * exampleGradients[f];
    // Held vertices: root handles brought back by their root's transform; loose
    // parts centred where the per-vertex unposing puts them.
    for (std::size_t r = 0; r < fixed.size(); ++r) {
      const Eigen::Vector3d back = Pj.bones[fixedBone_[r]].inverse().apply(Vj.row(fixed[r]).transpose());
      fixedPositions_.row(r) = back.transpose();
      fixedDelta_[j].row(r) = back.transpose() - rest_.V.row(fixed[r]);
    }
    const Eigen::MatrixXd vertexUnposed = rest_.V + delta_[j];
    looseTargets_.resize(static_cast<Eigen::Index>(loose.size()), 3);
    for (std::size_t c = 0; c < loose.size(); ++c)
      looseTargets_.row(c) = stitching_.centroid(static_cast<int>(c), vertexUnposed).transpose();
    stitching_.solve(targets_, fixedPositions_, looseTargets_, unposed_[j]);
    unposingResidual_ = std::max(unposingResidual_, stitching_.relativeResidual(targets_, unposed_[j]));

    // The example's nuance: deformation gradients of the unposed shape, or the
    // per-face unposed gradients themselves.
    if (options_.nuance == ContextOptions::Nuance::Stitched)
      faceDeformationGradients(rest_, unposed_[j], exampleGradients);
    else
      exampleGradients = targets_;
    for (Eigen::Index f = 0; f < m; ++f) {
      const std::size_t at = static_cast<std::size_t>(f * J + j);
      if (polar) {
        Eigen::Matrix3d Q, S;
        polarDecomposition(exampleGradients[f], Q, S);
        Eigen::Map<Eigen::Vector3d>(logRotations_.data() + 3 * at) = quaternionLog(matrixToQuaternion(Q));
        double* s = stretches_.data() + 6 * at;
        s[0] = S(0, 0), s[1] = S(1, 1), s[2] = S(2, 2), s[3] = S(0, 1), s[4] = S(0, 2), s[5] = S(1, 2);
      } else {
        Eigen::Map<Eigen::Matrix3d>(gradients_.data() + 9 * at) = exampleGradients[f];
      }
    }
  }
}

void ContextAwareDeformer::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  stretchWarning_.check(pose, "context");
  if (!bound_) throw Error("context: deform() called before bind()");
  if (static_cast<int>(pose.bones.size()) != sparse_.boneCount())
    throw Error("context: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " +
                std::to_string(sparse_.boneCount()));
  computeWeights(pose, all_);
  weights_ = all_.tail(all_.size() - offset_);
  if (faceMode())
    deformFace(pose, V);
  else
    deformVertex(pose, V);
  deformed_ = true;
}

void ContextAwareDeformer::deformVertex(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  // corrected = rest + sum_j a_j delta_j, by blocks of rows (the same sums in the
  // same order for every split).
  corrected_.resize(rest_.V.rows(), 3);
  parallelFor(rest_.V.rows(), kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    const Eigen::Index rows = e - b;
    auto block = corrected_.middleRows(b, rows);
    block = rest_.V.middleRows(b, rows);
    for (Eigen::Index j = 0; j < weights_.size(); ++j)
      if (weights_(j) != 0.0) block.noalias() += weights_(j) * delta_[j].middleRows(b, rows);
  });
  packBoneMatrices(pose.bones, bones_);
  linearBlend(sparse_, bones_, corrected_, V);
}

void ContextAwareDeformer::deformFace(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  const Eigen::Index m = rest_.faceCount();
  const int J = static_cast<int>(weights_.size());
  const double* a = weights_.data();
  // The rest pose's share: its nuance is the identity (no rotation, no stretch).
  const double identityShare = 1.0 - weights_.sum();
  blender_.blend(pose.bones, faceRotations_);
  static_assert(sizeof(Eigen::Quaterniond) == 4 * sizeof(double) && sizeof(Eigen::Matrix3d) == 9 * sizeof(double));
  const double* q = faceRotations_.front().coeffs().data();
  const bool polar = options_.mode == ContextOptions::Mode::FacePolar;
  parallelFor(m, kVertexGrain, [&](std::int64_t b, std::int64_t e) {
    if (polar)
      polarBlendKernel(b, e, J, a, identityShare, q, logRotations_.data(), stretches_.data(), targets_.front().data());
    else
      linearBlendKernel(b, e, J, a, identityShare, q, gradients_.data(), targets_.front().data());
  });
  const std::vector<int>& fixed = stitching_.fixedVertices();
  for (std::size_t r = 0; r < fixed.size(); ++r) {
    Eigen::Vector3d p = rest_.V.row(fixed[r]).transpose();
    for (int j = 0; j < J; ++j) p += a[j] * fixedDelta_[j].row(r).transpose();
    fixedPositions_.row(r) = pose.bones[fixedBone_[r]].apply(p).transpose();
  }
  centroids_.evaluate(pose.bones, a, looseTargets_);
  stitching_.solve(targets_, fixedPositions_, looseTargets_, X_);
  V = X_;
}

Statistics ContextAwareDeformer::statistics() const {
  Statistics s = {{"examples", static_cast<double>(centres_.size() - offset_)},
                  {"kernel width", width_},
                  {"example reproduction error", reproductionRms_},
                  {"example reproduction max error", reproductionMax_},
                  {"singular unposing transforms", singular_},
                  {"bind ms", bindMs_}};
  if (faceMode()) {
    s.emplace_back("unposing residual", unposingResidual_);
    s.emplace_back("loose components pinned", static_cast<double>(stitching_.looseComponents().size()));
    if (deformed_) s.emplace_back("stitching residual", stitching_.relativeResidual(targets_, X_));
  }
  return s;
}

DeformerInfo ContextAwareDeformer::info() {
  DeformerInfo info;
  info.name = "context";
  info.description =
      "Context-aware deformation: skinning corrected by example shapes blended in pose space (eqs. 7-10)";
  info.parameters = {
      ParameterSpec::choice("mode", "vertex", {"vertex", "face-linear", "face-polar"},
                            "vertex: per-vertex displacements (eq. 7); face-linear: per-face deformation gradients "
                            "blended linearly (eq. 9); face-polar: rotations blended in log-quaternion space and "
                            "stretches linearly (eq. 10)"),
      ParameterSpec::choice("kernel", "gaussian", {"gaussian", "inverse-multiquadric", "multiquadric", "linear"},
                            "Radial basis function phi(r) of the pose distance r (width s): exp(-(r/s)^2), "
                            "1/sqrt(1+(r/s)^2), sqrt(1+(r/s)^2) or r"),
      ParameterSpec::number("kernel-width", 0.0, 0.0, 100.0,
                            "Kernel width s in radians; 0 uses the mean distance between the example poses"),
      ParameterSpec::choice("pose-distance", "geodesic", {"geodesic", "absolute-geodesic", "chordal"},
                            "geodesic: sqrt of the sum over bones of the squared angle between the relative "
                            "rotations; absolute-geodesic: the same on the absolute (forward-kinematics) rotations; "
                            "chordal: the quaternion distance min |q -+ q'| instead of the angle"),
      ParameterSpec::flag("include-rest", true,
                          "Add the rest pose as an example without displacement, so poses near the rest pose "
                          "deform like plain skinning"),
      ParameterSpec::choice("nuance", "stitched", {"stitched", "per-face"},
                            "Face modes: take T_jf from the stitched unposed example (section 8.2.2; exact at the "
                            "examples up to the stitching residual) or from its per-face unposed gradients before "
                            "stitching (exact at the examples)")};
  info.capabilities.needsExamples = true;
  info.capabilities.leastSquaresFit = true;                    // in the per-face modes; the vertex mode is exact
  info.capabilities.frameStatistics = {"stitching residual"};  // per-face modes
  info.create = [](const ParameterSet& p) {
    ContextOptions o;
    const std::string& mode = p.text("mode");
    o.mode = mode == "face-linear"  ? ContextOptions::Mode::FaceLinear
             : mode == "face-polar" ? ContextOptions::Mode::FacePolar
                                    : ContextOptions::Mode::Vertex;
    const std::string& kernel = p.text("kernel");
    o.kernel = kernel == "inverse-multiquadric" ? ContextOptions::Kernel::InverseMultiquadric
               : kernel == "multiquadric"       ? ContextOptions::Kernel::Multiquadric
               : kernel == "linear"             ? ContextOptions::Kernel::Linear
                                                : ContextOptions::Kernel::Gaussian;
    const std::string& distance = p.text("pose-distance");
    o.distance = distance == "absolute-geodesic" ? ContextOptions::Distance::AbsoluteGeodesic
                 : distance == "chordal"         ? ContextOptions::Distance::Chordal
                                                 : ContextOptions::Distance::Geodesic;
    o.width = p.number("kernel-width");
    o.includeRest = p.flag("include-rest");
    o.nuance = p.text("nuance") == "per-face" ? ContextOptions::Nuance::PerFace : ContextOptions::Nuance::Stitched;
    return std::make_unique<ContextAwareDeformer>(o);
  };
  return info;
}

}  // namespace skinning::plugins
