#include "file_weight_solver.h"

#include <cmath>

#include "skinning/io/dmat.h"

namespace skinning::plugins {

Eigen::MatrixXd FileWeightSolver::solve(const Character& character, const Eigen::VectorXi&,
                                        const ProgressCallback& progress) {
  if (progress && !progress(0.0, "reading weights")) throw Cancelled();
  const Eigen::Index n = character.mesh.vertexCount();
  const int K = character.skeleton.boneCount();
  Eigen::MatrixXd W;
  std::string source;
  if (!path_.empty()) {
    W = io::readDmat(path_);
    io::expectShape(path_, W.rows(), W.cols(), n, K);
    source = path_;
  } else if (character.weights) {
    W = *character.weights;
    source = "the weights of " + character.directory.string();
    if (W.rows() != n || W.cols() != K)
      throw Error("file weights: " + source + " are " + std::to_string(W.rows()) + " x " + std::to_string(W.cols()) +
                  ", expected " + std::to_string(n) + " x " + std::to_string(K));
  } else {
    throw Error("file weights: " + character.directory.string() +
                " has no weights of its own (no W.dmat, no skin weights in the file); give --param path=W.dmat");
  }
  if (!W.allFinite()) throw Error("file weights: " + source + " contain NaN or infinite values");
  // Tiny negative values are rounding of an exporter; anything else is an error.
  Eigen::Index worst = 0, col = 0;
  const double smallest = W.size() ? W.minCoeff(&worst, &col) : 0.0;
  if (smallest < -1e-9)
    throw Error("file weights: " + source + ": vertex " + std::to_string(worst) + " has weight " +
                std::to_string(smallest) + " on bone " + std::to_string(col));
  W = W.cwiseMax(0.0);
  const Eigen::VectorXd sums = W.rowwise().sum();
  Eigen::Index renormalized = 0;
  double largestError = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(sums(i) > 0)) throw Error("file weights: " + source + ": vertex " + std::to_string(i) + " has no weight");
    const double error = std::abs(sums(i) - 1.0);
    largestError = std::max(largestError, error);
    if (error > 1e-12) {
      W.row(i) /= sums(i);
      ++renormalized;
    }
  }
  if (largestError > 1e-6)
    warn("file weights: " + std::to_string(renormalized) + " of " + std::to_string(n) + " rows of " + source +
         " did not sum to 1 (largest error " + std::to_string(largestError) + ") and were renormalized");
  double influences = 0;
  for (Eigen::Index i = 0; i < n; ++i) influences += static_cast<double>((W.row(i).array() > 0).count());
  statistics_ = {{"partition of unity error before normalizing", largestError},
                 {"renormalized rows", static_cast<double>(renormalized)},
                 {"influences per vertex", n ? influences / static_cast<double>(n) : 0.0}};
  if (progress && !progress(1.0, "reading weights")) throw Cancelled();
  return W;
}

WeightSolverInfo FileWeightSolver::info() {
  WeightSolverInfo info;
  info.name = "file";
  info.description = "The weights the character came with (W.dmat, or the skin weights of a glTF/FBX file)";
  info.parameters = {ParameterSpec::filePath(
      "path", "", "Weights file (#V x K .dmat); empty: the character's own weights (W.dmat or the file's skin)")};
  info.capabilities.usesCharacterWeights = true;
  info.create = [](const ParameterSet& p) { return std::make_unique<FileWeightSolver>(p.text("path")); };
  return info;
}

}  // namespace skinning::plugins
