#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "heat_weight_solver.h"
#include "skinning/synthetic.h"
#include "test_data.h"
#include "weight_fixtures.h"

using namespace skinning;
using plugins::HeatOptions;
using plugins::HeatReport;
using plugins::HeatWeightSolver;
using skinning::test::expectValidWeights;

namespace {

Eigen::VectorXi noHandles(const Character& c) { return Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1); }

// Mean weight of `bone` over each ring of the tube (vertices of equal x), by x.
std::vector<std::pair<double, double>> ringMeans(const Character& c, const Eigen::MatrixXd& W, int bone) {
  std::map<double, std::pair<double, int>> rings;
  for (Eigen::Index v = 0; v < W.rows(); ++v) {
    auto& [sum, count] = rings[c.mesh.V(v, 0)];
    sum += W(v, bone);
    ++count;
  }
  std::vector<std::pair<double, double>> out;
  for (const auto& [x, entry] : rings) out.emplace_back(x, entry.first / entry.second);
  return out;
}

// Appends `extra` (its own vertex indices) to `base` as a separate component.
void append(Mesh& base, const Mesh& extra) {
  const Eigen::Index n = base.vertexCount();
  base.V.conservativeResize(n + extra.vertexCount(), 3);
  base.V.bottomRows(extra.vertexCount()) = extra.V;
  base.F.conservativeResize(base.faceCount() + extra.faceCount(), 3);
  base.F.bottomRows(extra.faceCount()) = extra.F.array() + static_cast<int>(n);
}

Mesh tetrahedron(const Eigen::RowVector3d& centre, double size) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;
  m.V = (m.V * size).rowwise() + centre;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2;
  return m;
}

// Two parallel closed tubes along x (radius 0.35, length 4), A on the x axis and
// B at y = 0.9. Bone 0 runs along A's first quarter only (x in [0.2, 1]); bone 1
// along B (x in [0.2, 3.8]). The bones end inside the tubes, as in real rigs. The far end of tube A is nearer bone 1
// (0.55 away across the gap) than bone 0 (more than 1.5 away), but bone 1 is behind tube B's wall.
Character twoTubes() {
  TubeOptions options;
  options.bones = 1;
  const Mesh tube = makeTube(options).character.mesh;
  Character c;
  c.mesh = tube;
  Mesh b = tube;
  b.V.col(1).array() += 0.9;
  append(c.mesh, b);
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0.2, 0, 0, 0.2, 0.9, 0;
  tails << 1, 0, 0, 3.8, 0.9, 0;
  c.skeleton = Skeleton(heads, tails, Eigen::MatrixXi(0, 2));
  return c;
}

}  // namespace

TEST(HeatWeightSolver, TubeWeightsAreSmoothAlongTheAxisAndAPartitionOfUnity) {
  const SyntheticCharacter tube = makeTube();  // 4 bones along x, 12 rings per bone
  const Character& c = tube.character;
  HeatWeightSolver solver;
  const Eigen::VectorXi handles = noHandles(c);
  const Eigen::MatrixXd W = solver.solve(c, handles);
  expectValidWeights(W, handles, 4);
  const HeatReport& r = solver.report();
  EXPECT_LT(r.unityErrorBeforeNormalization, 1e-12);
  EXPECT_LT(r.largestClampingViolation, 1e-12);
  EXPECT_EQ(r.verticesWithoutVisibleBone, 0);  // a convex tube sees its whole axis
  EXPECT_EQ(r.invisibleComponents, 0);
  EXPECT_EQ(r.freeVertices, c.mesh.vertexCount());
  RecordProperty("unity_error_before_normalization", std::to_string(r.unityErrorBeforeNormalization));

  // Known answer: away from the caps every vertex is at distance r = 0.35 from
  // the axis, so H = c / r^2 everywhere and the weights are constant around each
  // ring. Along x the equation is then the 1D -w'' + w / r^2 = p / r^2, whose
  // solution on an infinite line, for bone 1's indicator p = [1 <= x <= 2], is
  // the indicator smoothed by the kernel exp(-|x|/r) / (2r). Compare the ring
  // means of bone 1 with it on x in [0.5, 2.5] (the caps at x = 0 and 4 change
  // it by less than 0.01 there).
  const double radius = 0.35;
  auto smoothedIndicator = [&](double x, double a, double b) {
    if (x < a) return 0.5 * (std::exp(-(a - x) / radius) - std::exp(-(b - x) / radius));
    if (x > b) return 0.5 * (std::exp(-(x - b) / radius) - std::exp(-(x - a) / radius));
    return 1.0 - 0.5 * std::exp(-(x - a) / radius) - 0.5 * std::exp(-(b - x) / radius);
  };
  const auto means = ringMeans(c, W, 1);
  double largestDeviation = 0, largestStep = 0;
  int compared = 0;
  for (std::size_t j = 0; j < means.size(); ++j) {
    const auto [x, w] = means[j];
    if (j > 0) largestStep = std::max(largestStep, std::abs(w - means[j - 1].second));
    if (x < 0.5 || x > 2.5) continue;
    largestDeviation = std::max(largestDeviation, std::abs(w - smoothedIndicator(x, 1.0, 2.0)));
    ++compared;
  }
  std::printf(
      "[heat] tube: bone 1's ring means within %.4f of the 1D heat solution (%d rings); largest ring "
      "step %.3f\n",
      largestDeviation, compared, largestStep);
  RecordProperty("deviation_from_1d_solution", std::to_string(largestDeviation));
  EXPECT_EQ(compared, 25);
  EXPECT_LT(largestDeviation, 0.02);
  // Smooth: the indicator jumps by 1 at x = 1, the heat by at most this per ring (1/12 apart).
  EXPECT_LT(largestStep, 0.15);
}

TEST(HeatWeightSolver, AVertexHiddenFromItsNearestBoneTakesAVisibleBone) {
  const Character c = twoTubes();
  const Eigen::Index tubeA = c.mesh.vertexCount() / 2;
  // The far end of tube A, on the side facing tube B.
  std::vector<int> facing;
  for (Eigen::Index v = 0; v < tubeA; ++v)
    if (c.mesh.V(v, 0) > 2.5 && c.mesh.V(v, 1) > 0.3) facing.push_back(static_cast<int>(v));
  ASSERT_GT(facing.size(), 10u);

  const Eigen::VectorXi handles = noHandles(c);
  HeatWeightSolver withVisibility;
  const Eigen::MatrixXd W = withVisibility.solve(c, handles);
  expectValidWeights(W, handles, 2);
  EXPECT_EQ(withVisibility.report().verticesWithoutVisibleBone, 0);
  HeatWeightSolver blind(HeatOptions{.visibility = false});
  const Eigen::MatrixXd B = blind.solve(c, handles);
  expectValidWeights(B, handles, 2);
  EXPECT_EQ(blind.report().visibilityQueries, 0);

  double visibleMin = 1, blindMean = 0;
  for (int v : facing) {
    visibleMin = std::min(visibleMin, W(v, 0));
    blindMean += B(v, 1) / double(facing.size());
  }
  RecordProperty("facing_weight_of_hidden_bone_without_visibility", std::to_string(blindMean));
  // With the test, tube A sees only its own bone: all of it is bone 0.
  EXPECT_GT(visibleMin, 1.0 - 1e-9);
  // Without it, tube B's bone reaches through the gap and takes these vertices.
  EXPECT_GT(blindMean, 0.5);
}

TEST(HeatWeightSolver, AComponentThatSeesNoBoneIsHeatedByItsNearestBoneWithAWarning) {
  SyntheticCharacter tube = makeTube();
  Character& c = tube.character;
  const Eigen::Index n = c.mesh.vertexCount();
  // Outside the tube, beside the middle of bone 3 (the bone is inside the tube's wall).
  append(c.mesh, tetrahedron({3.5, 0.6, 0.0}, 0.1));
  const Eigen::VectorXi handles = noHandles(c);
  WarningCollector warnings;
  HeatWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(c, handles);
  expectValidWeights(W, handles, 4);
  EXPECT_EQ(solver.report().components, 2);
  EXPECT_EQ(solver.report().invisibleComponents, 1);
  EXPECT_EQ(solver.report().invisibleComponentVertices, 4);
  EXPECT_EQ(solver.report().verticesWithoutVisibleBone, 4);
  EXPECT_TRUE(warnings.contains("1 of 2 connected components (4 vertices) see no bone"))
      << (warnings.warnings().empty() ? "no warning" : warnings.warnings().front());
  for (int i = 0; i < 4; ++i) EXPECT_GT(W(n + i, 3), 0.99) << "tetrahedron vertex " << i;
}

TEST(HeatWeightSolver, HandlesAreExactDirichletValuesAndTheRestIsHeat) {
  const SyntheticCharacter tube = makeTube();
  HeatWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(tube.character, tube.handles);
  expectValidWeights(W, tube.handles, 4);
  const HeatReport& r = solver.report();
  EXPECT_EQ(r.handleVertices, (tube.handles.array() >= 0).count());
  EXPECT_EQ(r.freeVertices + r.handleVertices, tube.character.mesh.vertexCount());
  EXPECT_LT(r.unityErrorBeforeNormalization, 1e-12);
  // The free vertices still blend: the joint at x = 2 is shared by bones 1 and 2.
  for (Eigen::Index v = 0; v < W.rows(); ++v)
    if (std::abs(tube.character.mesh.V(v, 0) - 2.0) < 1e-9) {
      EXPECT_NEAR(W(v, 1), 0.5, 0.02);
      EXPECT_NEAR(W(v, 2), 0.5, 0.02);
    }
  // A bone without handles still gets heat where it is nearest (harmonic gives it none).
  Eigen::VectorXi without2 = tube.handles;
  for (Eigen::Index v = 0; v < without2.size(); ++v)
    if (without2(v) == 2) without2(v) = -1;
  const Eigen::MatrixXd U = HeatWeightSolver().solve(tube.character, without2);
  expectValidWeights(U, without2, 4);
  EXPECT_GT(U.col(2).maxCoeff(), 0.7);  // 0.74: the 1D heat solution peaks at 1 - exp(-0.5 / 0.35)
}

TEST(HeatWeightSolver, HandMatchesHarmonicWeightsRoughly) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  const Eigen::VectorXi& handles = test::referenceHandles("hand");
  const int K = hand->skeleton.boneCount();
  const Eigen::MatrixXd H = test::solverWeights(*hand, handles);
  HeatWeightSolver pure, constrained;
  const Eigen::MatrixXd P = pure.solve(*hand, noHandles(*hand));
  expectValidWeights(P, noHandles(*hand), K);
  const Eigen::MatrixXd C = constrained.solve(*hand, handles);
  expectValidWeights(C, handles, K);
  auto compare = [&](const Eigen::MatrixXd& W, const char* label) {
    int sameDominant = 0;
    for (Eigen::Index v = 0; v < W.rows(); ++v) {
      Eigen::Index a, b;
      W.row(v).maxCoeff(&a);
      H.row(v).maxCoeff(&b);
      sameDominant += a == b;
    }
    const double agreement = double(sameDominant) / double(W.rows());
    const double meanL1 = (W - H).cwiseAbs().rowwise().sum().mean() / 2.0;  // total variation per vertex
    RecordProperty(std::string(label) + "_dominant_bone_agreement", std::to_string(agreement));
    RecordProperty(std::string(label) + "_mean_half_l1", std::to_string(meanL1));
    std::printf("[heat] hand, %s vs harmonic: same dominant bone on %.1f%% of vertices, mean half-L1 %.3f\n", label,
                100 * agreement, meanL1);
    return std::pair{agreement, meanL1};
  };
  const auto [pureAgreement, pureL1] = compare(P, "pure");
  const auto [constrainedAgreement, constrainedL1] = compare(C, "constrained");
  EXPECT_GT(pureAgreement, 0.7);
  EXPECT_LT(pureL1, 0.35);
  // The handles pull heat towards harmonic's answer.
  EXPECT_GT(constrainedAgreement, pureAgreement);
  EXPECT_LT(constrainedL1, pureL1);
  EXPECT_LT(pure.report().unityErrorBeforeNormalization, 1e-9);
}

TEST(HeatWeightSolver, DoozyWithLooseBitsSolvesWithoutHandles) {
  // Blender's bone heat reports "failed to find solution for one or more bones"
  // on characters with loose parts; doozy has 36 components (buttons, eyes, ...).
  SKINNING_REQUIRE_DATASET(doozy, "doozy");
  const int K = doozy->skeleton.boneCount();
  HeatWeightSolver solver;
  const Eigen::VectorXi none = noHandles(*doozy);
  const Eigen::MatrixXd W = solver.solve(*doozy, none);
  expectValidWeights(W, none, K);
  const HeatReport& r = solver.report();
  EXPECT_EQ(r.components, 36);
  // Every loose part of doozy is sunk into the body or faces a bone, so each has
  // vertices that see one: the others take diffused heat (H = 0 there), and no
  // component needs the nearest-bone rule.
  EXPECT_EQ(r.invisibleComponents, 0);
  EXPECT_GT(r.verticesWithoutVisibleBone, 1000);
  EXPECT_LT(r.unityErrorBeforeNormalization, 1e-9);
  RecordProperty("vertices_without_visible_bone", std::to_string(r.verticesWithoutVisibleBone));
  std::printf(
      "[heat] doozy: %d of %d components see no bone; %d vertices see none; visibility %.0f ms, factor "
      "%.0f ms, solve %.0f ms; clamping %.2g\n",
      r.invisibleComponents, r.components, r.verticesWithoutVisibleBone, r.visibilityMs, r.factorMs, r.solveMs,
      r.largestClampingViolation);
  // The same with the reference handles as constraints.
  const Eigen::VectorXi& handles = test::referenceHandles("doozy");
  const Eigen::MatrixXd C = HeatWeightSolver().solve(*doozy, handles);
  expectValidWeights(C, handles, K);
}

TEST(HeatWeightSolver, BigVegasLoosePartsThatSeeNoBoneMoveWithTheirNearestBone) {
  SKINNING_REQUIRE_DATASET(vegas, "big_vegas");
  const int K = vegas->skeleton.boneCount();
  WarningCollector warnings;
  HeatWeightSolver solver;
  const Eigen::VectorXi none = noHandles(*vegas);
  const Eigen::MatrixXd W = solver.solve(*vegas, none);
  expectValidWeights(W, none, K);
  const HeatReport& r = solver.report();
  EXPECT_EQ(r.components, 13);
  EXPECT_EQ(r.invisibleComponents, 2);  // the singular case: no H on them at all
  EXPECT_EQ(r.invisibleComponentVertices, 98);
  EXPECT_TRUE(warnings.contains("2 of 13 connected components (98 vertices) see no bone"));
  // Each such component is dominated by a bone that passes near it (big_vegas
  // has no degenerate triangles, so the labels are those of connectedComponents).
  const Components components = connectedComponents(vegas->mesh);
  const double diagonal = boundingBoxDiagonal(vegas->mesh.V);
  const Skeleton& skeleton = vegas->skeleton;
  ASSERT_EQ(r.invisibleComponentLabels.size(), 2u);
  for (int c : r.invisibleComponentLabels) {
    Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
    Eigen::RowVectorXd meanRow = Eigen::RowVectorXd::Zero(K);
    int size = 0;
    for (Eigen::Index v = 0; v < W.rows(); ++v)
      if (components.label(v) == c) centroid += vegas->mesh.V.row(v), meanRow += W.row(v), ++size;
    centroid /= size;
    meanRow /= size;
    Eigen::Index dominant;
    const double share = meanRow.maxCoeff(&dominant);
    const Eigen::RowVector3d a = skeleton.heads().row(dominant), b = skeleton.tails().row(dominant);
    const double t = std::clamp((centroid - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    const double gap = (centroid - (a + t * (b - a))).norm() / diagonal;
    std::printf(
        "[heat] big_vegas: component %d (%d vertices) sees no bone: %.0f%% bone %d, %.3f of the diagonal "
        "from it\n",
        c, size, 100 * share, int(dominant), gap);
    EXPECT_LT(gap, 0.05) << "component " << c;
    EXPECT_GT(share, 0.5) << "component " << c;
  }
}

TEST(HeatWeightSolver, DegenerateTrianglesAndIsolatedVerticesGiveFiniteRows) {
  SyntheticCharacter tube = makeTube();
  Character& c = tube.character;
  const int n = static_cast<int>(c.mesh.vertexCount());
  c.mesh.V.conservativeResize(n + 3, 3);
  c.mesh.V.row(n) << 1.5, 2.0, 0.0;  // in no face, outside the tube
  c.mesh.V.row(n + 1) = c.mesh.V.row(0) + Eigen::RowVector3d(0.1, 0, 0);
  c.mesh.V.row(n + 2) = c.mesh.V.row(0) + Eigen::RowVector3d(0.2, 0, 0);
  c.mesh.F.conservativeResize(c.mesh.faceCount() + 1, 3);
  c.mesh.F.bottomRows(1) << 0, n + 1, n + 2;  // zero area
  const Eigen::VectorXi handles = noHandles(c);
  WarningCollector warnings;
  HeatWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(c, handles);
  expectValidWeights(W, handles, 4);
  EXPECT_EQ(solver.report().degenerateFaces, 1);
  EXPECT_EQ(solver.report().isolatedVertices, 3);
  EXPECT_TRUE(warnings.contains("degenerate"));
  EXPECT_EQ(W(n, 1), 1.0);  // (1.5, 2, 0): behind the wall, so its nearest bone, 1
}

TEST(HeatWeightSolver, ParametersChangeTheWeightsAsDocumented) {
  SyntheticCharacter tube = makeTube(TubeOptions{.bones = 6});
  const Character& c = tube.character;
  const Eigen::VectorXi none = noHandles(c);
  const Eigen::MatrixXd base = HeatWeightSolver().solve(c, none);
  // A larger heat constant keeps the weights closer to the nearest-bone indicator.
  const Eigen::MatrixXd sharp = HeatWeightSolver(HeatOptions{.heatConstant = 100}).solve(c, none);
  const Eigen::MatrixXd soft = HeatWeightSolver(HeatOptions{.heatConstant = 0.01}).solve(c, none);
  expectValidWeights(sharp, none, 6);
  expectValidWeights(soft, none, 6);
  auto blended = [](const Eigen::MatrixXd& W) { return (W.rowwise().maxCoeff().array() < 0.9).count(); };
  EXPECT_LT(blended(sharp), blended(base));
  EXPECT_LT(blended(base), blended(soft));
  // max-influences keeps the largest weights, renormalized.
  const Eigen::MatrixXd two = HeatWeightSolver(HeatOptions{.maxInfluences = 2}).solve(c, none);
  expectValidWeights(two, none, 6);
  EXPECT_LE((two.array() > 0).rowwise().count().maxCoeff(), 2);
  EXPECT_GT((soft.array() > 1e-6).rowwise().count().maxCoeff(), 2);
}

TEST(HeatWeightSolver, BadInputIsAClearError) {
  const SyntheticCharacter tube = makeTube();
  HeatWeightSolver solver;
  auto message = [&](const Character& c, const Eigen::VectorXi& handles) {
    try {
      solver.solve(c, handles);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(tube.character, tube.handles.head(10)).find("10 handle entries"), std::string::npos);
  Eigen::VectorXi outOfRange = tube.handles;
  outOfRange(3) = 4;
  EXPECT_NE(message(tube.character, outOfRange).find("outside -1..3"), std::string::npos);
  Character broken = tube.character;
  broken.mesh.V(7, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(broken, tube.handles).find("heat weights: vertex 7 has a non-finite coordinate"),
            std::string::npos);
  Character badFace = tube.character;
  badFace.mesh.F(5, 2) = static_cast<int>(badFace.mesh.vertexCount());
  EXPECT_NE(message(badFace, tube.handles).find("face 5"), std::string::npos);
  EXPECT_THROW(HeatWeightSolver(HeatOptions{.heatConstant = 0}), Error);
  EXPECT_THROW(HeatWeightSolver(HeatOptions{.maxInfluences = -1}), Error);
}

TEST(HeatWeightSolver, ProgressCanCancelAndStatisticsAreNamed) {
  const SyntheticCharacter tube = makeTube();
  std::vector<std::string> stages;
  auto cancelAtFactorization = [&](double, std::string_view stage) {
    if (stages.empty() || stages.back() != stage) stages.emplace_back(stage);
    return stage != "factorization";
  };
  EXPECT_THROW(HeatWeightSolver().solve(tube.character, tube.handles, cancelAtFactorization), Cancelled);
  EXPECT_EQ(stages, (std::vector<std::string>{"visibility", "Laplacian", "factorization"}));
  HeatWeightSolver solver;
  solver.solve(tube.character, noHandles(tube.character));
  const Statistics s = solver.statistics();
  for (const char* name : {"vertices without a visible bone", "components without a visible bone", "visibility ms",
                           "factor ms", "solve ms", "partition of unity error before normalization"})
    EXPECT_TRUE(findStatistic(s, name).has_value()) << name;
  EXPECT_EQ(*findStatistic(s, "partition of unity error before normalization"),
            solver.report().unityErrorBeforeNormalization);
  EXPECT_GT(*findStatistic(s, "visibility queries"), 0);
}

TEST(HeatWeightSolver, RegistersWithItsParameters) {
  Registry registry;
  registry.add(HeatWeightSolver::info());
  const auto& info = registry.weightSolvers.get("heat", "weight solver");
  ASSERT_EQ(info.parameters.size(), 3u);
  auto solver = registry.weightSolvers.create("heat", {"max-influences=1", "visibility=false"}, "weight solver");
  const SyntheticCharacter tube = makeTube();
  const Eigen::MatrixXd W = solver->solve(tube.character, tube.handles);
  EXPECT_EQ((W.array() > 0).rowwise().count().maxCoeff(), 1);
  EXPECT_THROW(registry.weightSolvers.create("heat", {"heat-constant=0"}, "weight solver"), Error);
}
