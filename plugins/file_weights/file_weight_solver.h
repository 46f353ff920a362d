#pragma once
// Weight solver `file`: the skinning weights a character came with, so an
// artist's or a file's own rig can be compared with solved weights (harmonic,
// ...) on the same mesh and skeleton.
//
// Source, in order: the `path` parameter (a #V x K .dmat, text or binary); else
// Character::weights (a W.dmat in a dataset folder, or the skin weights of a
// glTF/FBX file). Handles are ignored. Rows that do not sum to 1 are renormalized
// with one warning; negative or non-finite weights and all-zero rows are errors.
#include "skinning/plugin/registry.h"

namespace skinning::plugins {

class FileWeightSolver : public WeightSolver {
 public:
  explicit FileWeightSolver(std::string path = {}) : path_(std::move(path)) {}
  // Returns #V x K weights in [0, 1] with rows summing to 1. Throws Error when the
  // character has no weights of its own and no path is given, or the weights are
  // unusable (wrong shape, negative, NaN, an all-zero row).
  Eigen::MatrixXd solve(const Character& character, const Eigen::VectorXi& handles,
                        const ProgressCallback& progress = {}) override;
  Statistics statistics() const override { return statistics_; }

  static WeightSolverInfo info();

 private:
  std::string path_;
  Statistics statistics_;
};

}  // namespace skinning::plugins
