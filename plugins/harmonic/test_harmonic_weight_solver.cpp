#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "harmonic_weight_solver.h"
#include "skinning/synthetic.h"
#include "test_data.h"
#include "weight_fixtures.h"

using namespace skinning;
using plugins::HarmonicOptions;
using plugins::HarmonicReport;
using plugins::HarmonicWeightSolver;
using skinning::test::expectValidWeights;
using skinning::test::statistic;

namespace {

// The tube with `extra` appended as a separate component (vertex indices of
// extra's faces are local to it).
Character withExtraComponent(const Character& base, const Mesh& extra) {
  Character c = base;
  const Eigen::Index n = base.mesh.vertexCount();
  c.mesh.V.conservativeResize(n + extra.vertexCount(), 3);
  c.mesh.V.bottomRows(extra.vertexCount()) = extra.V;
  c.mesh.F.conservativeResize(base.mesh.faceCount() + extra.faceCount(), 3);
  c.mesh.F.bottomRows(extra.faceCount()) = extra.F.array() + static_cast<int>(n);
  return c;
}

// A small tetrahedron centred at `centre`.
Mesh tetrahedron(const Eigen::RowVector3d& centre, double size) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;
  m.V = (m.V * size).rowwise() + centre;
  m.F.resize(4, 3);
  m.F << 0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2;
  return m;
}

}  // namespace

TEST(HarmonicWeightSolver, TubeWeightsArePartitionOfUnityAndOneHotOnHandles) {
  const SyntheticCharacter tube = makeTube();
  HarmonicWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(tube.character, tube.handles);
  expectValidWeights(W, tube.handles, 4);
  const HarmonicReport& r = solver.report();
  EXPECT_LT(r.unityErrorBeforeClamping, 1e-9);
  EXPECT_LT(r.largestClampingViolation, 1e-9);  // the tube's triangles are not obtuse
  EXPECT_EQ(r.freeVertices + r.handleVertices, tube.character.mesh.vertexCount());
  EXPECT_EQ(r.handlelessComponents, 0);
  EXPECT_GE(r.totalMs, r.factorMs);
  // The same numbers, named, for hosts.
  const Statistics statistics = solver.statistics();
  const auto named = std::find_if(statistics.begin(), statistics.end(), [](const auto& entry) {
    return entry.first == "partition of unity error before clamping";
  });
  ASSERT_NE(named, statistics.end());
  EXPECT_EQ(named->second, r.unityErrorBeforeClamping);
  // Between handles the weights really blend: a vertex midway between the
  // handles of bones 1 and 2 (at x = 2) is shared about equally.
  for (Eigen::Index v = 0; v < W.rows(); ++v)
    if (std::abs(tube.character.mesh.V(v, 0) - 2.0) < 1e-9) {
      EXPECT_NEAR(W(v, 1), 0.5, 0.02) << "vertex " << v;
      EXPECT_NEAR(W(v, 2), 0.5, 0.02) << "vertex " << v;
    }
}

TEST(HarmonicWeightSolver, TwoBoneTubeWeightsVaryMonotonicallyAlongTheAxis) {
  TubeOptions options;
  options.bones = 2;
  const SyntheticCharacter tube = makeTube(options);
  const Eigen::MatrixXd W = HarmonicWeightSolver().solve(tube.character, tube.handles);
  // Ring by ring along x, the weight of bone 1 never decreases (bone 0's never increases).
  std::map<double, double> ringWeight;  // x -> mean w_1 over the ring
  std::map<double, int> ringSize;
  for (Eigen::Index v = 0; v < W.rows(); ++v) {
    ringWeight[tube.character.mesh.V(v, 0)] += W(v, 1);
    ++ringSize[tube.character.mesh.V(v, 0)];
  }
  double previous = -1;
  int increases = 0;
  for (const auto& [x, sum] : ringWeight) {
    const double w = sum / ringSize[x];
    EXPECT_GE(w, previous - 1e-12) << "at x = " << x;
    if (w > previous + 1e-3) ++increases;
    previous = w;
  }
  EXPECT_GT(increases, 5);  // strictly rising between the handles, not a step
}

class HarmonicOnReferenceHandles : public ::testing::TestWithParam<std::string> {};

TEST_P(HarmonicOnReferenceHandles, PartitionOfUnityBeforeClampingAndExactHandles) {
  SKINNING_REQUIRE_DATASET(character, GetParam());
  const Eigen::VectorXi& handles = test::referenceHandles(GetParam());
  HarmonicWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(*character, handles);
  expectValidWeights(W, handles, character->skeleton.boneCount());
  EXPECT_LT(solver.report().unityErrorBeforeClamping, 1e-9);
  // Obtuse triangles let the harmonic solution leave [0, 1] a little before clamping.
  const double violation = solver.report().largestClampingViolation;
  EXPECT_LT(violation, 0.3);
  RecordProperty("largest_clamping_violation", std::to_string(violation));
}

INSTANTIATE_TEST_SUITE_P(Datasets, HarmonicOnReferenceHandles,
                         ::testing::Values("hand", "cylinder", "context-aware", "doozy", "mousey", "big_vegas",
                                           "sphere"),
                         [](const auto& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(HarmonicWeightSolver, CylinderDatasetWeightsVaryMonotonicallyAlongTheAxis) {
  SKINNING_REQUIRE_DATASET(cylinder, "cylinder");
  const Eigen::VectorXi& handles = test::referenceHandles("cylinder");
  ASSERT_EQ(cylinder->skeleton.boneCount(), 2);
  const Eigen::MatrixXd W = HarmonicWeightSolver().solve(*cylinder, handles);
  // Bone 0 points to +z, bone 1 to -z. Between the handles, sort the vertices by
  // z into slabs: the mean w_0 of each slab rises with z.
  const Eigen::MatrixXd& V = cylinder->mesh.V;
  double top0 = -1e9, bottom0 = 1e9, top1 = -1e9;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (handles(v) == 0) bottom0 = std::min(bottom0, V(v, 2)), top0 = std::max(top0, V(v, 2));
    if (handles(v) == 1) top1 = std::max(top1, V(v, 2));
  }
  ASSERT_LT(top1, bottom0) << "expected the handle of bone 1 below the handle of bone 0";
  const int slabs = 20;
  std::vector<double> sum(slabs, 0.0);
  std::vector<int> count(slabs, 0);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    if (handles(v) >= 0 || V(v, 2) <= top1 || V(v, 2) >= bottom0) continue;
    const int slab = std::min(slabs - 1, int((V(v, 2) - top1) / (bottom0 - top1) * slabs));
    sum[slab] += W(v, 0);
    ++count[slab];
  }
  double previous = 0;
  for (int s = 0; s < slabs; ++s) {
    ASSERT_GT(count[s], 0) << "slab " << s;
    const double mean = sum[s] / count[s];
    EXPECT_GT(mean, previous) << "slab " << s;
    previous = mean;
  }
  EXPECT_GT(previous, 0.8);
}

TEST(HarmonicWeightSolver, HandlelessComponentTakesTheWeightsOfTheNearestVertexWithAWarning) {
  const SyntheticCharacter tube = makeTube();
  // A small closed component just outside the tube near x = 3.9 (bone 3), with no handle.
  const Character c = withExtraComponent(tube.character, tetrahedron({3.9, 0.6, 0.0}, 0.1));
  Eigen::VectorXi handles = Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1);
  handles.head(tube.handles.size()) = tube.handles;
  WarningCollector warnings;
  HarmonicWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(c, handles);
  expectValidWeights(W, handles, 4);
  EXPECT_TRUE(warnings.contains("1 of 2 connected components (4 vertices) contain no handle vertex"))
      << (warnings.warnings().empty() ? "no warning" : warnings.warnings().front());
  EXPECT_EQ(solver.report().handlelessComponents, 1);
  EXPECT_EQ(solver.report().handlelessVertices, 4);
  // The tetrahedron moves with the end of the tube: mostly bone 3, as one piece.
  const Eigen::Index first = tube.character.mesh.vertexCount();
  EXPECT_GT(W(first, 3), 0.9);
  for (int i = 1; i < 4; ++i) EXPECT_EQ(W.row(first + i), W.row(first));
}

TEST(HarmonicWeightSolver, BoneWithoutHandlesGetsZeroWeightWithAWarning) {
  const SyntheticCharacter tube = makeTube();
  Eigen::VectorXi handles = tube.handles;
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (handles(v) == 2) handles(v) = -1;
  WarningCollector warnings;
  HarmonicWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(tube.character, handles);
  expectValidWeights(W, handles, 4);
  EXPECT_EQ(W.col(2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(warnings.contains("1 bone(s) have no handle vertex and get zero weight everywhere: 2"));
  EXPECT_EQ(solver.report().bonesWithoutHandles, std::vector<int>{2});
  // The gap is shared by the neighbours: at x = 2.5 (middle of bone 2) bones 1 and 3 split it.
  for (Eigen::Index v = 0; v < W.rows(); ++v)
    if (std::abs(tube.character.mesh.V(v, 0) - 2.5) < 1e-9) {
      EXPECT_NEAR(W(v, 1), 0.5, 0.02);
    }
}

TEST(HarmonicWeightSolver, DegenerateTrianglesAndIsolatedVerticesGiveFiniteWeights) {
  SyntheticCharacter tube = makeTube();
  Character& c = tube.character;
  const int n = static_cast<int>(c.mesh.vertexCount());
  // One extra vertex in no face, and a zero-area triangle hanging off vertex 0.
  c.mesh.V.conservativeResize(n + 3, 3);
  c.mesh.V.row(n) << 1.0, 2.0, 0.0;
  c.mesh.V.row(n + 1) = c.mesh.V.row(0) + Eigen::RowVector3d(0.1, 0, 0);
  c.mesh.V.row(n + 2) = c.mesh.V.row(0) + Eigen::RowVector3d(0.2, 0, 0);
  c.mesh.F.conservativeResize(c.mesh.faceCount() + 1, 3);
  c.mesh.F.bottomRows(1) << 0, n + 1, n + 2;
  Eigen::VectorXi handles = Eigen::VectorXi::Constant(n + 3, -1);
  handles.head(n) = tube.handles;
  WarningCollector warnings;
  HarmonicWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(c, handles);
  expectValidWeights(W, handles, 4);
  EXPECT_EQ(solver.report().degenerateFaces, 1);
  // The collinear vertices are joined to the tube only by the degenerate triangle:
  // they are a handle-less component for the Laplacian, as is the isolated vertex.
  EXPECT_EQ(solver.report().handlelessComponents, 3);
  EXPECT_TRUE(warnings.contains("degenerate"));
}

TEST(HarmonicWeightSolver, DoozyHandlelessComponentsMoveWithANearbyBone) {
  SKINNING_REQUIRE_DATASET(doozy, "doozy");
  const Eigen::VectorXi& handles = test::referenceHandles("doozy");
  WarningCollector warnings;
  HarmonicWeightSolver solver;
  const Eigen::MatrixXd W = solver.solve(*doozy, handles);
  expectValidWeights(W, handles, doozy->skeleton.boneCount());
  EXPECT_EQ(solver.report().components, 36);
  EXPECT_EQ(solver.report().handlelessComponents, 2);
  EXPECT_EQ(solver.report().handlelessVertices, 281);
  EXPECT_TRUE(warnings.contains("2 of 36 connected components (281 vertices)"));
  // Each of those components is rigidly attached: one weight row for all its
  // vertices, dominated by a bone that passes near it.
  const Components components = connectedComponents(doozy->mesh);
  std::vector<int> handleCount(components.count, 0);
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (handles(v) >= 0) ++handleCount[components.label(v)];
  const Skeleton& skeleton = doozy->skeleton;
  const double diagonal = boundingBoxDiagonal(doozy->mesh.V);
  for (int comp = 0; comp < components.count; ++comp) {
    if (handleCount[comp] > 0) continue;
    Eigen::Index first = -1;
    Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
    int size = 0;
    for (Eigen::Index v = 0; v < handles.size(); ++v)
      if (components.label(v) == comp) {
        if (first < 0) first = v;
        EXPECT_EQ(W.row(v), W.row(first));
        centroid += doozy->mesh.V.row(v);
        ++size;
      }
    centroid /= size;
    Eigen::Index dominant;
    W.row(first).maxCoeff(&dominant);
    const Eigen::RowVector3d a = skeleton.heads().row(dominant), b = skeleton.tails().row(dominant);
    const double t = std::clamp((centroid - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    EXPECT_LT((centroid - (a + t * (b - a))).norm(), 0.1 * diagonal) << "component " << comp;
  }
}

TEST(HarmonicWeightSolver, MaxInfluencesKeepsTheLargestWeightsRenormalized) {
  SyntheticCharacter tube = makeTube(TubeOptions{.bones = 6});
  // Handles on one side of the tube only, so that more than two bones reach each vertex.
  Eigen::VectorXi handles = tube.handles;
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (tube.character.mesh.V(v, 1) < 0.1) handles(v) = -1;
  const Eigen::MatrixXd all = HarmonicWeightSolver().solve(tube.character, handles);
  const Eigen::MatrixXd two =
      HarmonicWeightSolver(HarmonicOptions{.maxInfluences = 2, .domain = {}}).solve(tube.character, handles);
  expectValidWeights(two, handles, 6);
  EXPECT_LE((two.array() > 0).rowwise().count().maxCoeff(), 2);
  EXPECT_GT((all.array() > 1e-6).rowwise().count().maxCoeff(), 2);  // the limit did something
  // Kept weights keep their ratio.
  for (Eigen::Index v = 0; v < two.rows(); v += 37) {
    Eigen::Index top;
    all.row(v).maxCoeff(&top);
    EXPECT_GT(two(v, top), 0.0);
    EXPECT_GE(two(v, top), all(v, top) - 1e-12);
  }
}

TEST(HarmonicWeightSolver, BadInputIsAClearError) {
  const SyntheticCharacter tube = makeTube();
  HarmonicWeightSolver solver;
  auto message = [&](const Eigen::VectorXi& handles) {
    try {
      solver.solve(tube.character, handles);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(tube.handles.head(10)).find("10 handle entries"), std::string::npos);
  EXPECT_NE(message(Eigen::VectorXi::Constant(tube.handles.size(), -1)).find("no handle vertices"), std::string::npos);
  Eigen::VectorXi outOfRange = tube.handles;
  outOfRange(3) = 4;
  EXPECT_NE(message(outOfRange).find("outside -1..3"), std::string::npos);
  EXPECT_THROW(HarmonicWeightSolver(HarmonicOptions{.maxInfluences = -1, .domain = {}}), Error);
  Character broken = tube.character;
  broken.mesh.V(7, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    solver.solve(broken, tube.handles);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 7 has a non-finite coordinate"), std::string::npos);
  }
}

TEST(HarmonicWeightSolver, ProgressCanCancel) {
  const SyntheticCharacter tube = makeTube();
  std::vector<std::string> stages;
  auto cancelAtFactorization = [&](double, std::string_view stage) {
    stages.emplace_back(stage);
    return stage != "factorization";
  };
  EXPECT_THROW(HarmonicWeightSolver().solve(tube.character, tube.handles, cancelAtFactorization), Cancelled);
  EXPECT_EQ(stages, (std::vector<std::string>{"Laplacian", "factorization"}));
}

TEST(HarmonicWeightSolver, RegistersWithItsParameter) {
  Registry registry;
  registry.add(HarmonicWeightSolver::info());
  const auto& info = registry.weightSolvers.get("harmonic", "weight solver");
  ASSERT_EQ(info.parameters.size(), 3u);
  EXPECT_EQ(info.parameters[0].name, "max-influences");
  EXPECT_EQ(info.parameters[1].name, "domain");
  EXPECT_EQ(info.parameters[2].name, "tet-size");
  auto solver = registry.weightSolvers.create("harmonic", {"max-influences=1"}, "weight solver");
  const SyntheticCharacter tube = makeTube();
  const Eigen::MatrixXd W = solver->solve(tube.character, tube.handles);
  EXPECT_EQ((W.array() > 0).rowwise().count().maxCoeff(), 1);
  EXPECT_THROW(registry.weightSolvers.create("harmonic", {"max-influences=-2"}, "weight solver"), Error);
}

// ---- domain=volume ------------------------------------------------------------------------

namespace {

HarmonicOptions volumeOptions(double tetSize = 0) {
  HarmonicOptions o;
  o.domain.volume = true;
  o.domain.tetSize = tetSize;
  return o;
}

}  // namespace

// The capped cylinder with two bones that do not touch, no handle vertices:
// the bones alone fix the weights, and between them the weight of bone 0 on
// the surface is linear in x (1/2 at the middle by symmetry), independent of
// the angle around the axis.
TEST(HarmonicWeightSolver, VolumeWeightIsLinearAlongTheAxisBetweenTheBones) {
  const test::CappedCylinder cylinder = test::makeCappedCylinder();
  HarmonicWeightSolver solver(volumeOptions(0.03));
  const Eigen::MatrixXd W = solver.solve(cylinder.character, cylinder.handles);
  expectValidWeights(W, cylinder.handles, 2);
  const Statistics s = solver.statistics();
  EXPECT_EQ(statistic(s, "solid components"), 1);
  EXPECT_GT(statistic(s, "tetrahedra"), 1000);
  EXPECT_GT(statistic(s, "bone samples"), 10);
  EXPECT_LT(statistic(s, "partition of unity error before clamping"), 1e-9);
  EXPECT_EQ(statistic(s, "largest clamping violation"), 0.0);
  // The surface vertices in the gap, a radius away from the bones' tips, and
  // the straight line through their weights (least squares).
  const auto& V = cylinder.character.mesh.V;
  const double from = cylinder.boneEnd + 0.3, to = cylinder.boneStart - 0.3;
  Eigen::MatrixXd A(0, 2);
  Eigen::VectorXd b(0);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (V(v, 0) >= from && V(v, 0) <= to) {
      A.conservativeResize(A.rows() + 1, 2);
      b.conservativeResize(b.size() + 1);
      A.row(A.rows() - 1) << 1.0, V(v, 0) - 2.0;
      b(b.size() - 1) = W(v, 0);
    }
  ASSERT_GT(A.rows(), 40);
  const Eigen::Vector2d line = A.colPivHouseholderQr().solve(b);
  const double residual = (A * line - b).cwiseAbs().maxCoeff();
  std::printf(
      "[volume harmonic] gap line: w(2) = %.4f, slope %.4f (1D between the tips: %.4f), largest residual %.2e\n",
      line(0), line(1), -1.0 / (cylinder.boneStart - cylinder.boneEnd), residual);
  EXPECT_NEAR(line(0), 0.5, 0.01);
  EXPECT_LT(residual, 0.01);
  // Steeper than nowhere, flatter than the full drop across the gap's inner part.
  EXPECT_LT(line(1), -0.5 / (cylinder.boneStart - cylinder.boneEnd));
  EXPECT_GT(line(1), -1.0 / (to - from));
  // Near each bone the weight is that bone's: above 0.9 around the middle of bone 0.
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    if (std::abs(V(v, 0) - 0.9) < 0.1) {
      EXPECT_GT(W(v, 0), 0.9) << v;
    }
}

// Handle vertices stay exact in the volume; the bones add their samples.
TEST(HarmonicWeightSolver, VolumeKeepsTheHandlesExact) {
  const SyntheticCharacter tube = makeTube();
  HarmonicWeightSolver solver(volumeOptions());
  const Eigen::MatrixXd W = solver.solve(tube.character, tube.handles);
  expectValidWeights(W, tube.handles, tube.character.skeleton.boneCount());
  EXPECT_LT(statistic(solver.statistics(), "partition of unity error before clamping"), 1e-9);
  EXPECT_EQ(statistic(solver.statistics(), "bones outside the solids"), 0);
}

// An open component (a square sheet), a closed one without a bone inside (a
// tetrahedron) and a bone outside the mesh: counted and warned; the sheet and
// the tetrahedron take the nearest solved weights, the outside bone none.
TEST(HarmonicWeightSolver, VolumeCountsAndWarnsAboutWhatItCannotFill) {
  test::CappedCylinder cylinder = test::makeCappedCylinder(8, 12);
  Mesh sheet;
  sheet.V.resize(4, 3);
  sheet.V << 0.8, 0.5, -0.1, 1.0, 0.5, -0.1, 1.0, 0.5, 0.1, 0.8, 0.5, 0.1;
  sheet.F.resize(2, 3);
  sheet.F << 0, 1, 2, 0, 2, 3;
  Character c = withExtraComponent(withExtraComponent(cylinder.character, sheet),
                                   tetrahedron(Eigen::RowVector3d(3.1, 0.6, 0), 0.05));
  Eigen::MatrixXd heads(3, 3), tails(3, 3);
  heads << c.skeleton.heads(), Eigen::RowVector3d(2, 3, 0);
  tails << c.skeleton.tails(), Eigen::RowVector3d(2, 4, 0);
  Eigen::MatrixXi edges(2, 2);
  edges << 0, 1, 0, 2;
  c.skeleton = Skeleton(heads, tails, edges);
  c.animation.reset();
  const Eigen::VectorXi handles = Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1);
  WarningCollector warnings;
  HarmonicWeightSolver solver(volumeOptions());
  const Eigen::MatrixXd W = solver.solve(c, handles);
  expectValidWeights(W, handles, 3);
  const Statistics s = solver.statistics();
  EXPECT_EQ(statistic(s, "solid components"), 2);  // the cylinder and the tetrahedron
  EXPECT_EQ(statistic(s, "open components"), 1);
  EXPECT_EQ(statistic(s, "surface-solved vertices"), 4);
  EXPECT_EQ(statistic(s, "bones outside the solids"), 1);
  EXPECT_EQ(statistic(s, "handle-less components"), 2);  // the sheet, the tetrahedron
  EXPECT_TRUE(warnings.contains("1 open and 0 self-intersecting of 3 components"))
      << ::testing::PrintToString(warnings.warnings());
  EXPECT_TRUE(warnings.contains("1 bones lie outside every filled component (bones 2)"));
  EXPECT_TRUE(warnings.contains("contain no handle vertex"));
  EXPECT_EQ(W.col(2).maxCoeff(), 0.0);
  const Eigen::Index n = cylinder.character.mesh.vertexCount();
  for (int v = 0; v < 4; ++v) EXPECT_GT(W(n + v, 0), 0.9) << "sheet vertex " << v;        // beside bone 0
  for (int v = 4; v < 8; ++v) EXPECT_GT(W(n + v, 1), 0.9) << "tetrahedron vertex " << v;  // beside bone 1
}

// Self-intersecting: two overlapping closed tubes in one component cannot be
// filled; they are solved on the surface with their handles.
TEST(HarmonicWeightSolver, VolumeSolvesSelfIntersectingComponentsOnTheSurface) {
  const SyntheticCharacter tube = makeTube();
  Character c = tube.character;
  // Glue a shifted copy to the tube by sharing nothing but overlapping it, and
  // merge the two into one component through a shared vertex.
  Mesh copy = tube.character.mesh;
  copy.V.col(1).array() += 0.2;
  c = withExtraComponent(c, copy);
  const Eigen::Index n = tube.character.mesh.vertexCount();
  for (Eigen::Index f = tube.character.mesh.faceCount(); f < c.mesh.faceCount(); ++f)
    for (int k = 0; k < 3; ++k)
      if (c.mesh.F(f, k) == n) c.mesh.F(f, k) = 0;  // vertex 0 shared: one (non-manifold) component
  Eigen::VectorXi handles(c.mesh.vertexCount());
  handles << tube.handles, tube.handles;
  handles(n) = -1;
  WarningCollector warnings;
  HarmonicWeightSolver solver(volumeOptions());
  const Eigen::MatrixXd W = solver.solve(c, handles);
  expectValidWeights(W, handles, tube.character.skeleton.boneCount());
  const Statistics s = solver.statistics();
  EXPECT_EQ(statistic(s, "solid components"), 0);
  EXPECT_EQ(statistic(s, "open components") + statistic(s, "self-intersecting components"), 1);
  EXPECT_EQ(statistic(s, "tetrahedra"), 0);
  EXPECT_TRUE(warnings.contains("cannot be filled"));
}

TEST(HarmonicWeightSolver, VolumeRegistersItsParametersAndNeedsAConstraint) {
  Registry registry;
  registry.add(HarmonicWeightSolver::info());
  auto solver = registry.weightSolvers.create("harmonic", {"domain=volume", "tet-size=0.1"}, "weight solver");
  const test::CappedCylinder cylinder = test::makeCappedCylinder(6, 10);
  const Eigen::MatrixXd W = solver->solve(cylinder.character, cylinder.handles);
  expectValidWeights(W, cylinder.handles, 2);
  EXPECT_THROW(registry.weightSolvers.create("harmonic", {"domain=solid"}, "weight solver"), Error);
  // No handles and the bones moved out of the cylinder: nothing fixes the weights.
  Character away = cylinder.character;
  away.skeleton = Skeleton(away.skeleton.heads().rowwise() + Eigen::RowVector3d(0, 5, 0),
                           away.skeleton.tails().rowwise() + Eigen::RowVector3d(0, 5, 0), Eigen::MatrixXi(0, 2));
  away.animation.reset();
  EXPECT_THROW(solver->solve(away, cylinder.handles), Error);
  // On the surface the same input is an error too (no handles).
  HarmonicWeightSolver surface;
  EXPECT_THROW(surface.solve(cylinder.character, cylinder.handles), Error);
}
