#include <gtest/gtest.h>

#include <filesystem>

#include "file_weight_solver.h"
#include "scratch_folder.h"
#include "skinning/io/dmat.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
namespace fs = std::filesystem;

namespace {
using skinning::test::errorOf;

// Positive weights whose rows sum to 1 + 0.1 * (i % 3): a real exporter's rounding.
Eigen::MatrixXd unnormalizedWeights(Eigen::Index n, int K) {
  Eigen::MatrixXd W(n, K);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < K; ++k) W(i, k) = 1.0 + static_cast<double>((i + k) % 5);
  for (Eigen::Index i = 0; i < n; ++i) W.row(i) *= (1.0 + 0.1 * static_cast<double>(i % 3)) / W.row(i).sum();
  return W;
}
}  // namespace

TEST(FileWeightSolver, ReturnsTheCharactersOwnWeightsRenormalizedWithOneWarning) {
  SyntheticCharacter tube = makeTube();
  const Eigen::Index n = tube.character.mesh.vertexCount();
  const int K = tube.character.skeleton.boneCount();
  const Eigen::MatrixXd raw = unnormalizedWeights(n, K);
  tube.character.weights = raw;
  plugins::FileWeightSolver solver;
  WarningCollector warnings;
  const Eigen::MatrixXd W = solver.solve(tube.character, Eigen::VectorXi::Constant(n, -1));
  ASSERT_EQ(W.rows(), n);
  ASSERT_EQ(W.cols(), K);
  EXPECT_LT((W.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-15);
  // Each row is the raw row divided by its own sum, nothing else.
  for (Eigen::Index i = 0; i < n; ++i) EXPECT_LT((W.row(i) - raw.row(i) / raw.row(i).sum()).norm(), 1e-15);
  ASSERT_EQ(warnings.warnings().size(), 1u);
  EXPECT_TRUE(warnings.contains("did not sum to 1 (largest error 0.2"));
  EXPECT_EQ(solver.statistics()[1].second, static_cast<double>(2 * n / 3));
}

TEST(FileWeightSolver, ReadsAWeightsFileAndIgnoresHandles) {
  SyntheticCharacter tube = makeTube();
  const Eigen::Index n = tube.character.mesh.vertexCount();
  const int K = tube.character.skeleton.boneCount();
  Eigen::MatrixXd raw = unnormalizedWeights(n, K);
  for (Eigen::Index i = 0; i < n; ++i) raw.row(i) /= raw.row(i).sum();
  const skinning::test::ScratchFolder dir("file_weights");
  const fs::path path = dir / "weights.dmat";
  io::writeDmat(path, raw);
  plugins::FileWeightSolver solver(path.string());
  WarningCollector warnings;
  const Eigen::MatrixXd W = solver.solve(tube.character, tube.handles);
  EXPECT_LT((W - raw).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_TRUE(warnings.warnings().empty());
}

TEST(FileWeightSolver, UnusableWeightsAreClearErrors) {
  SyntheticCharacter tube = makeTube();
  const Eigen::Index n = tube.character.mesh.vertexCount();
  const int K = tube.character.skeleton.boneCount();
  const Eigen::VectorXi none = Eigen::VectorXi::Constant(n, -1);
  plugins::FileWeightSolver solver;
  EXPECT_NE(errorOf([&] { solver.solve(tube.character, none); }).find("has no weights of its own"), std::string::npos);
  Eigen::MatrixXd W = Eigen::MatrixXd::Constant(n, K, 1.0 / K);
  W(3, 1) = -0.5;
  tube.character.weights = W;
  EXPECT_NE(errorOf([&] { solver.solve(tube.character, none); }).find("vertex 3 has weight -0.5"), std::string::npos);
  W(3, 1) = std::nan("");
  tube.character.weights = W;
  EXPECT_NE(errorOf([&] { solver.solve(tube.character, none); }).find("NaN"), std::string::npos);
  W.row(3).setZero();
  tube.character.weights = W;
  EXPECT_NE(errorOf([&] { solver.solve(tube.character, none); }).find("vertex 3 has no weight"), std::string::npos);
  tube.character.weights = Eigen::MatrixXd::Constant(n, K + 1, 0.1);
  EXPECT_NE(errorOf([&] { solver.solve(tube.character, none); }).find("expected " + std::to_string(n)),
            std::string::npos);
}
