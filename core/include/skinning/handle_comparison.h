#pragma once
// Agreement between two handle selections (section 4.1: "compare your technique
// with the provided solution"), bone by bone.
//
// A handle selection is #V integers, the bone that vertex i is a handle of or -1
// (see HandleSelector). For bone k with selected set S_k and reference set R_k:
//
//   iou      = |S_k ∩ R_k| / |S_k ∪ R_k|   (1 when both are empty)
//   coverage = |S_k ∩ R_k| / |R_k|         (fraction of the reference covered;
//                                           1 when R_k is empty)
#include <string>
#include <vector>

#include <Eigen/Core>

namespace skinning {

struct BoneHandleComparison {
  int selected = 0;      // |S_k|
  int reference = 0;     // |R_k|
  int intersection = 0;  // |S_k ∩ R_k|
  int unionCount = 0;    // |S_k ∪ R_k|
  double iou = 1.0;
  double coverage = 1.0;
};

// selected, reference: #V bone indices or -1. Returns boneCount entries.
// Throws Error for different sizes or an index outside [-1, boneCount).
std::vector<BoneHandleComparison> compareHandles(const Eigen::VectorXi& selected, const Eigen::VectorXi& reference,
                                                 int boneCount);

// Over all bones of a comparison.
struct HandleComparisonSummary {
  BoneHandleComparison pooled;  // counts summed over the bones; iou and coverage of the sums
  int bonesWithReference = 0;   // bones with a non-empty reference handle
  double meanIou = 1.0;         // means over the bones with a reference handle
  double meanCoverage = 1.0;
  std::vector<int> emptyBones;  // bones whose selection is empty
};
HandleComparisonSummary summarizeHandleComparison(const std::vector<BoneHandleComparison>& comparison);

// The comparison as a text table: one line per bone, then a line "all" pooling
// the counts over all bones, the mean IoU and coverage over the bones that have
// reference handles, and the bones whose selection is empty.
std::string formatHandleComparison(const std::vector<BoneHandleComparison>& comparison);

}  // namespace skinning
