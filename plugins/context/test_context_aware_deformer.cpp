#include <gtest/gtest.h>

#include <iostream>

#include "context_aware_deformer.h"
#include "deformer_fixtures.h"
#include "skinning/geometry/face_rotations.h"
#include "skinning/geometry/poisson_stitching.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using namespace skinning::test;

namespace {

using Options = plugins::ContextOptions;

double statistic(const Statistics& s, const std::string& name) {
  for (const auto& [key, value] : s)
    if (key == name) return value;
  ADD_FAILURE() << "no statistic '" << name << "'";
  return 0;
}

Eigen::MatrixXd lbs(const Mesh& rest, const Eigen::MatrixXd& W, const SkeletonPose& pose, const Eigen::MatrixXd& P) {
  BoneMatrices bones;
  packBoneMatrices(pose.bones, bones);
  Eigen::MatrixXd out;
  linearBlend(SparseWeights::fromDense(W), bones, P, out);
  (void)rest;
  return out;
}

// The tube with three example shapes: LBS of the rest shape plus a smooth bulge
// (a different one per example), at three different poses. The bulge is the
// "nuance" the examples teach.
struct TubeWithExamples {
  TubeWithExamples() : tube(makeTube()), W(tubeRampWeights(tube, 0.3)) {
    const Character& c = tube.character;
    const int K = c.skeleton.boneCount();
    std::vector<PoseParameters> poses(3, PoseParameters::rest(K));
    poses[0] = bentTube(K, 40);
    poses[1].local[2] = Eigen::Quaterniond(Eigen::AngleAxisd(-0.6, Eigen::Vector3d::UnitY()));
    poses[2].local[1] = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(0.2, 0.3, 1).normalized()));
    poses[2].local[3] = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitX()));
    for (int j = 0; j < 3; ++j) {
      Eigen::MatrixXd bulge = Eigen::MatrixXd::Zero(c.mesh.vertexCount(), 3);
      for (Eigen::Index i = 0; i < c.mesh.vertexCount(); ++i) {
        const double x = c.mesh.V(i, 0), y = c.mesh.V(i, 1), z = c.mesh.V(i, 2);
        const double r = std::hypot(y, z);
        if (r < 1e-9) continue;
        const double amount = 0.06 * (j + 1) * std::exp(-std::pow((x - 1.0 - j) / 0.4, 2));
        bulge.row(i) << 0, amount * y / r, amount * z / r;
      }
      bulges.push_back(bulge);
      ExamplePose e;
      e.name = "eg" + std::to_string(j);
      e.pose = poses[j];
      e.V = lbs(c.mesh, W, forwardKinematics(c.skeleton, poses[j]), c.mesh.V + bulge);
      examples.push_back(e);
    }
  }
  const Character& c() const { return tube.character; }
  BindInput input() const { return {c().mesh, c().skeleton, W, tube.handles, examples}; }
  SyntheticCharacter tube;
  Eigen::MatrixXd W;
  std::vector<ExamplePose> examples;
  std::vector<Eigen::MatrixXd> bulges;
};

std::unique_ptr<plugins::ContextAwareDeformer> make(Options::Mode mode,
                                                    Options::Nuance nuance = Options::Nuance::Stitched) {
  Options o;
  o.mode = mode;
  o.nuance = nuance;
  return std::make_unique<plugins::ContextAwareDeformer>(o);
}

// Per-face skinning without examples (what the face modes start from), from the
// core pieces: Markley face rotations, Poisson-stitched with the root handle fixed.
Eigen::MatrixXd perFaceBase(const Mesh& rest, const Skeleton& skeleton, const Eigen::MatrixXd& W,
                            const Eigen::VectorXi& handles, const SkeletonPose& pose) {
  std::vector<int> root;
  const std::vector<int> fixed = rootHandleVertices(skeleton, handles, rest.vertexCount(), "test", &root);
  const SparseWeights sparse = SparseWeights::fromDense(W);
  FaceRotationBlender blender;
  blender.bind(rest.F, sparse);
  PoissonStitching stitching;
  stitching.bind(rest, fixed);
  LbsCentroids centroids;
  centroids.bind(stitching.looseComponents(), sparse, rest.V);
  std::vector<Eigen::Quaterniond> q;
  blender.blend(pose.bones, q);
  std::vector<Eigen::Matrix3d> targets(q.size());
  for (std::size_t f = 0; f < q.size(); ++f) targets[f] = q[f].toRotationMatrix();
  Eigen::MatrixXd fixedPositions(fixed.size(), 3), loose, X;
  for (std::size_t r = 0; r < fixed.size(); ++r)
    fixedPositions.row(r) = pose.bones[root[r]].apply(rest.V.row(fixed[r]).transpose()).transpose();
  centroids.evaluate(pose.bones, nullptr, loose);
  stitching.solve(targets, fixedPositions, loose, X);
  return X;
}

const Options::Mode kModes[] = {Options::Mode::Vertex, Options::Mode::FaceLinear, Options::Mode::FacePolar};
const char* kModeNames[] = {"vertex", "face-linear", "face-polar"};

}  // namespace

TEST(ContextAwareDeformer, VertexModeUnposesAndReproducesTheExamplesExactly) {
  TubeWithExamples t;
  auto deformer = make(Options::Mode::Vertex);
  deformer->bind(t.input());
  const auto unposed = deformer->unposedExamples();
  ASSERT_EQ(unposed.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    // The examples were made by LBS of rest + bulge, so unposing recovers it.
    EXPECT_LT(maxRowDistance(unposed[j], t.c().mesh.V + t.bulges[j]), 1e-12) << j;
    Eigen::MatrixXd V;
    deformer->deform(forwardKinematics(t.c().skeleton, t.examples[j].pose), V);
    EXPECT_LT(maxRowDistance(V, t.examples[j].V), 1e-12) << j;
    // a_j(P_i) = delta_ij.
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(deformer->exampleWeights()(i), i == j ? 1.0 : 0.0, 1e-12);
  }
  EXPECT_LT(statistic(deformer->statistics(), "example reproduction max error"), 1e-12);
}

TEST(ContextAwareDeformer, EveryModeGivesTheRestMeshAtTheRestPose) {
  TubeWithExamples t;
  for (int m = 0; m < 3; ++m) {
    auto deformer = make(kModes[m]);
    deformer->bind(t.input());
    Eigen::MatrixXd V;
    deformer->deform(restPose(t.c().skeleton), V);
    EXPECT_LT(maxRowDistance(V, t.c().mesh.V), 1e-10) << kModeNames[m];
    EXPECT_LT(deformer->exampleWeights().cwiseAbs().maxCoeff(), 1e-12) << kModeNames[m];
  }
}

// The face modes start from per-face skinning (not LBS, which made these
// examples), so what they must show is what the examples add: the result at P_j
// is much closer to S_j than per-face skinning alone; with nuance=per-face it is
// S_j exactly.
TEST(ContextAwareDeformer, FaceModesReproduceTheExamplesUpToTheStitchingResidual) {
  TubeWithExamples t;
  const double diagonal = boundingBoxDiagonal(t.c().mesh.V);
  for (int m = 1; m < 3; ++m) {
    auto stitched = make(kModes[m]);
    auto exact = make(kModes[m], Options::Nuance::PerFace);
    stitched->bind(t.input());
    exact->bind(t.input());
    const auto stats = stitched->statistics();
    const double residual = statistic(stats, "unposing residual");
    EXPECT_GT(residual, 1e-3) << kModeNames[m];
    EXPECT_LT(residual, 0.25) << kModeNames[m];
    for (int j = 0; j < 3; ++j) {
      const SkeletonPose pose = forwardKinematics(t.c().skeleton, t.examples[j].pose);
      Eigen::MatrixXd V, Vexact;
      stitched->deform(pose, V);
      exact->deform(pose, Vexact);
      const double error = rmsRowDistance(V, t.examples[j].V) / diagonal;
      const double base =
          rmsRowDistance(perFaceBase(t.c().mesh, t.c().skeleton, t.W, t.tube.handles, pose), t.examples[j].V) /
          diagonal;
      EXPECT_LT(error, 0.5 * base) << kModeNames[m] << " example " << j;
      EXPECT_LT(maxRowDistance(Vexact, t.examples[j].V), 1e-10 * diagonal) << kModeNames[m] << " example " << j;
    }
    EXPECT_LT(statistic(exact->statistics(), "example reproduction max error"), 1e-10) << kModeNames[m];
  }
}

TEST(ContextAwareDeformer, ExampleWeightsInterpolateAndSumToOne) {
  TubeWithExamples t;
  for (auto kernel : {Options::Kernel::Gaussian, Options::Kernel::InverseMultiquadric, Options::Kernel::Multiquadric,
                      Options::Kernel::Linear})
    for (auto distance : {Options::Distance::Geodesic, Options::Distance::AbsoluteGeodesic, Options::Distance::Chordal})
      for (bool includeRest : {true, false}) {
        Options o;
        o.kernel = kernel;
        o.distance = distance;
        o.includeRest = includeRest;
        plugins::ContextAwareDeformer deformer(o);
        deformer.bind(t.input());
        for (int j = 0; j < 3; ++j) {
          const Eigen::VectorXd a = deformer.exampleWeightsAt(forwardKinematics(t.c().skeleton, t.examples[j].pose));
          for (int i = 0; i < 3; ++i) EXPECT_NEAR(a(i), i == j ? 1.0 : 0.0, 1e-10);
        }
        // Halfway between two examples: weights sum to one over all centres.
        PoseParameters mid = t.examples[0].pose;
        for (std::size_t k = 0; k < mid.local.size(); ++k)
          mid.local[k] = slerpShortest(t.examples[0].pose.local[k], t.examples[1].pose.local[k], 0.5);
        const Eigen::VectorXd a = deformer.exampleWeightsAt(forwardKinematics(t.c().skeleton, mid));
        if (!includeRest) {
          EXPECT_NEAR(a.sum(), 1.0, 1e-12);
        }
        EXPECT_TRUE(a.allFinite());
      }
}

TEST(ContextAwareDeformer, BadInputIsAClearError) {
  TubeWithExamples t;
  plugins::ContextAwareDeformer deformer;
  Eigen::MatrixXd V;
  EXPECT_THROW(deformer.deform(restPose(t.c().skeleton), V), Error);
  const std::vector<ExamplePose> none;
  try {
    deformer.bind({t.c().mesh, t.c().skeleton, t.W, t.tube.handles, none});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("needs example shapes"), std::string::npos) << e.what();
  }
  std::vector<ExamplePose> duplicate = {t.examples[0], t.examples[0]};
  duplicate[1].name = "copy";
  EXPECT_THROW(deformer.bind({t.c().mesh, t.c().skeleton, t.W, t.tube.handles, duplicate}), Error);
  std::vector<ExamplePose> wrongSize = {t.examples[0]};
  wrongSize[0].V.conservativeResize(10, 3);
  EXPECT_THROW(deformer.bind({t.c().mesh, t.c().skeleton, t.W, t.tube.handles, wrongSize}), Error);
  std::vector<ExamplePose> wrongPose = {t.examples[0]};
  wrongPose[0].pose.local.pop_back();
  EXPECT_THROW(deformer.bind({t.c().mesh, t.c().skeleton, t.W, t.tube.handles, wrongPose}), Error);
  Options negativeWidth;
  negativeWidth.width = -1.0;
  EXPECT_THROW(plugins::ContextAwareDeformer{negativeWidth}, Error);
}

TEST(ContextAwareDeformer, DeclaresItsParameters) {
  const DeformerInfo info = plugins::ContextAwareDeformer::info();
  EXPECT_EQ(info.name, "context");
  EXPECT_TRUE(info.capabilities.needsExamples);
  ParameterSet p = info.defaults();
  EXPECT_EQ(p.text("mode"), "vertex");
  EXPECT_THROW(p.assign("mode=sideways"), Error);
  p.assign("mode=face-polar");
  p.assign("kernel=inverse-multiquadric");
  TubeWithExamples t;
  auto d = info.create(p);
  d->bind(t.input());
  Eigen::MatrixXd V;
  d->deform(restPose(t.c().skeleton), V);
  EXPECT_LT(maxRowDistance(V, t.c().mesh.V), 1e-10);
}

// ---- the context-aware dataset ---------------------------------------------

#ifdef SKINNING_HAVE_HARMONIC
namespace {

struct LeaveOneOut {
  double lbs, context;
};

}  // namespace

TEST(ContextAwareDeformerData, ReproducesEachExampleAtItsPose) {
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  ASSERT_EQ(c->examples.size(), 4u);
  const Eigen::MatrixXd& W = harmonicWeights("context-aware");
  const Eigen::VectorXi& H = referenceHandles("context-aware");
  const double diagonal = boundingBoxDiagonal(c->mesh.V);
  double worstBase = 0;
  for (const ExamplePose& e : c->examples)
    worstBase =
        std::max(worstBase,
                 rmsRowDistance(perFaceBase(c->mesh, c->skeleton, W, H, forwardKinematics(c->skeleton, e.pose)), e.V) /
                     diagonal);
  for (int variant = 0; variant < 5; ++variant) {
    const int m = variant == 0 ? 0 : 1 + (variant - 1) % 2;
    const Options::Nuance nuance = variant >= 3 ? Options::Nuance::PerFace : Options::Nuance::Stitched;
    auto deformer = make(kModes[m], nuance);
    WarningCollector quiet;
    deformer->bind({c->mesh, c->skeleton, W, H, c->examples});
    double worstRms = 0, worstMax = 0;
    for (std::size_t j = 0; j < c->examples.size(); ++j) {
      Eigen::MatrixXd V;
      deformer->deform(forwardKinematics(c->skeleton, c->examples[j].pose), V);
      worstRms = std::max(worstRms, rmsRowDistance(V, c->examples[j].V) / diagonal);
      worstMax = std::max(worstMax, maxRowDistance(V, c->examples[j].V) / diagonal);
    }
    const auto stats = deformer->statistics();
    std::cout << "[ context-aware ] mode " << kModeNames[m]
              << (nuance == Options::Nuance::PerFace ? " (per-face nuance)" : "") << ": reproduction RMS " << worstRms
              << ", max " << worstMax << " (of the bounding-box diagonal; per-face skinning alone: RMS " << worstBase
              << ")";
    if (m > 0) std::cout << ", unposing residual " << statistic(stats, "unposing residual");
    std::cout << ", bind " << statistic(stats, "bind ms") << " ms\n";
    EXPECT_NEAR(statistic(stats, "example reproduction error"), worstRms, 1e-12);
    Eigen::MatrixXd V;
    deformer->deform(restPose(c->skeleton), V);
    EXPECT_LT(maxRowDistance(V, c->mesh.V) / diagonal, 1e-10) << kModeNames[m] << " at the rest pose";
    if (m == 0 || nuance == Options::Nuance::PerFace) {
      EXPECT_LT(worstMax, 1e-10) << kModeNames[m];
    } else {
      EXPECT_LT(worstRms, 0.3 * worstBase) << kModeNames[m];
    }
  }
}

TEST(ContextAwareDeformerData, LeaveOneOutContextBeatsPlainSkinning) {
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  const Eigen::MatrixXd& W = harmonicWeights("context-aware");
  const Eigen::VectorXi& H = referenceHandles("context-aware");
  const double diagonal = boundingBoxDiagonal(c->mesh.V);
  for (int variant = 0; variant < 5; ++variant) {
    const int m = variant == 0 ? 0 : 1 + (variant - 1) % 2;
    const Options::Nuance nuance = variant >= 3 ? Options::Nuance::PerFace : Options::Nuance::Stitched;
    for (std::size_t out = 0; out < c->examples.size(); ++out) {
      std::vector<ExamplePose> others;
      for (std::size_t j = 0; j < c->examples.size(); ++j)
        if (j != out) others.push_back(c->examples[j]);
      auto deformer = make(kModes[m], nuance);
      WarningCollector quiet;
      deformer->bind({c->mesh, c->skeleton, W, H, others});
      const SkeletonPose pose = forwardKinematics(c->skeleton, c->examples[out].pose);
      Eigen::MatrixXd V;
      deformer->deform(pose, V);
      const LeaveOneOut e{rmsRowDistance(lbs(c->mesh, W, pose, c->mesh.V), c->examples[out].V) / diagonal,
                          rmsRowDistance(V, c->examples[out].V) / diagonal};
      const double base = rmsRowDistance(perFaceBase(c->mesh, c->skeleton, W, H, pose), c->examples[out].V) / diagonal;
      std::cout << "[ context-aware ] leave out " << c->examples[out].name << ", mode " << kModeNames[m]
                << (nuance == Options::Nuance::PerFace ? " (per-face nuance)" : "") << ": RMS error lbs " << e.lbs
                << ", perface " << base << ", context " << e.context << " (of the bounding-box diagonal)\n";
      // Each mode improves on the skinning it corrects: LBS for the vertex mode,
      // per-face skinning for the face modes.
      EXPECT_LT(e.context, m == 0 ? e.lbs : base) << kModeNames[m] << " without " << c->examples[out].name;
    }
  }
}
#endif
