#include "skinning/handle_comparison.h"

#include <cstdio>
#include <string>

#include "skinning/error.h"

namespace skinning {
namespace {

void checkHandles(const Eigen::VectorXi& handles, int boneCount, const char* what) {
  for (Eigen::Index v = 0; v < handles.size(); ++v)
    if (handles(v) < -1 || handles(v) >= boneCount)
      throw Error(std::string("handle comparison: ") + what + " handles name bone " + std::to_string(handles(v)) +
                  " at vertex " + std::to_string(v) + ", outside -1.." + std::to_string(boneCount - 1));
}

double ratio(int numerator, int denominator) { return denominator > 0 ? double(numerator) / denominator : 1.0; }

std::string row(const char* label, const BoneHandleComparison& c) {
  char line[128];
  std::snprintf(line, sizeof line, "%5s %9d %10d %13d %7d %7.3f %9.3f\n", label, c.selected, c.reference,
                c.intersection, c.unionCount, c.iou, c.coverage);
  return line;
}

}  // namespace

std::vector<BoneHandleComparison> compareHandles(const Eigen::VectorXi& selected, const Eigen::VectorXi& reference,
                                                 int boneCount) {
  if (boneCount < 0) throw Error("handle comparison: negative bone count");
  if (selected.size() != reference.size())
    throw Error("handle comparison: the selection has " + std::to_string(selected.size()) + " entries, the reference " +
                std::to_string(reference.size()) + " (one per vertex each)");
  checkHandles(selected, boneCount, "selected");
  checkHandles(reference, boneCount, "reference");

  std::vector<BoneHandleComparison> result(static_cast<std::size_t>(boneCount));
  for (Eigen::Index v = 0; v < selected.size(); ++v) {
    const int s = selected(v), r = reference(v);
    if (s >= 0) ++result[s].selected;
    if (r >= 0) ++result[r].reference;
    if (s >= 0 && s == r) ++result[s].intersection;
  }
  for (auto& c : result) {
    c.unionCount = c.selected + c.reference - c.intersection;
    c.iou = ratio(c.intersection, c.unionCount);
    c.coverage = ratio(c.intersection, c.reference);
  }
  return result;
}

HandleComparisonSummary summarizeHandleComparison(const std::vector<BoneHandleComparison>& comparison) {
  HandleComparisonSummary summary;
  double iouSum = 0, coverageSum = 0;
  for (std::size_t k = 0; k < comparison.size(); ++k) {
    const auto& c = comparison[k];
    summary.pooled.selected += c.selected;
    summary.pooled.reference += c.reference;
    summary.pooled.intersection += c.intersection;
    summary.pooled.unionCount += c.unionCount;
    if (c.reference > 0) {
      ++summary.bonesWithReference;
      iouSum += c.iou;
      coverageSum += c.coverage;
    }
    if (c.selected == 0) summary.emptyBones.push_back(static_cast<int>(k));
  }
  summary.pooled.iou = ratio(summary.pooled.intersection, summary.pooled.unionCount);
  summary.pooled.coverage = ratio(summary.pooled.intersection, summary.pooled.reference);
  if (summary.bonesWithReference > 0) {
    summary.meanIou = iouSum / summary.bonesWithReference;
    summary.meanCoverage = coverageSum / summary.bonesWithReference;
  }
  return summary;
}

std::string formatHandleComparison(const std::vector<BoneHandleComparison>& comparison) {
  std::string text = " bone  selected  reference  intersection   union     IoU  coverage\n";
  for (std::size_t k = 0; k < comparison.size(); ++k) text += row(std::to_string(k).c_str(), comparison[k]);
  const HandleComparisonSummary summary = summarizeHandleComparison(comparison);
  text += row("all", summary.pooled);
  char line[160];
  std::snprintf(line, sizeof line, "mean over the %d bones with reference handles: IoU %.3f, coverage %.3f\n",
                summary.bonesWithReference, summary.meanIou, summary.meanCoverage);
  text += line;
  std::string empty;
  for (int k : summary.emptyBones) empty += (empty.empty() ? "" : ", ") + std::to_string(k);
  text += "bones with no selected vertex: " + (empty.empty() ? std::string("none") : empty) + "\n";
  return text;
}

}  // namespace skinning
