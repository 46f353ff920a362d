// Tests of core's handle comparison (handle_comparison.h), which evaluates the handle selectors.
#include <gtest/gtest.h>

#include "skinning/error.h"
#include "skinning/handle_comparison.h"

using namespace skinning;

TEST(HandleComparison, CountsOverlapPerBone) {
  Eigen::VectorXi selected(8), reference(8);
  selected << 0, 0, 0, 1, 1, -1, -1, 2;
  reference << 0, 0, -1, 1, 0, 1, -1, -1;
  const auto c = compareHandles(selected, reference, 4);
  ASSERT_EQ(c.size(), 4u);
  // Bone 0: selected {0,1,2}, reference {0,1,4}: intersection 2, union 4.
  EXPECT_EQ(c[0].selected, 3);
  EXPECT_EQ(c[0].reference, 3);
  EXPECT_EQ(c[0].intersection, 2);
  EXPECT_EQ(c[0].unionCount, 4);
  EXPECT_DOUBLE_EQ(c[0].iou, 0.5);
  EXPECT_DOUBLE_EQ(c[0].coverage, 2.0 / 3.0);
  // Bone 1: selected {3,4}, reference {3,5}.
  EXPECT_EQ(c[1].intersection, 1);
  EXPECT_DOUBLE_EQ(c[1].iou, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(c[1].coverage, 0.5);
  // Bone 2: selected only -> IoU 0, nothing to cover.
  EXPECT_DOUBLE_EQ(c[2].iou, 0.0);
  EXPECT_DOUBLE_EQ(c[2].coverage, 1.0);
  // Bone 3: in neither.
  EXPECT_EQ(c[3].unionCount, 0);
  EXPECT_DOUBLE_EQ(c[3].iou, 1.0);
}

TEST(HandleComparison, TableHasOneLinePerBoneAndAPooledLine) {
  Eigen::VectorXi selected(4), reference(4);
  selected << 0, 0, -1, -1;
  reference << 0, 1, 1, -1;
  const std::string table = formatHandleComparison(compareHandles(selected, reference, 2));
  EXPECT_NE(table.find("    0         2          1             1       2   0.500     1.000"), std::string::npos)
      << table;
  EXPECT_NE(table.find("    1         0          2             0       2   0.000     0.000"), std::string::npos)
      << table;
  EXPECT_NE(table.find("  all         2          3             1       4   0.250     0.333"), std::string::npos)
      << table;
  EXPECT_NE(table.find("mean over the 2 bones with reference handles: IoU 0.250, coverage 0.500"), std::string::npos);
  EXPECT_NE(table.find("bones with no selected vertex: 1"), std::string::npos);
}

TEST(HandleComparison, SummaryPoolsAndAveragesOverBonesWithReference) {
  Eigen::VectorXi selected(6), reference(6);
  selected << 0, 0, 1, -1, 2, -1;
  reference << 0, 1, 1, 1, -1, -1;
  const HandleComparisonSummary s = summarizeHandleComparison(compareHandles(selected, reference, 4));
  EXPECT_EQ(s.bonesWithReference, 2);
  EXPECT_DOUBLE_EQ(s.meanIou, (0.5 + 1.0 / 3.0) / 2);
  EXPECT_DOUBLE_EQ(s.meanCoverage, (1.0 + 1.0 / 3.0) / 2);
  EXPECT_EQ(s.pooled.intersection, 2);
  EXPECT_EQ(s.pooled.unionCount, 2 + 3 + 1);
  EXPECT_EQ(s.emptyBones, std::vector<int>{3});
}

TEST(HandleComparison, MismatchedInputIsAnError) {
  EXPECT_THROW(compareHandles(Eigen::VectorXi::Zero(3), Eigen::VectorXi::Zero(4), 1), Error);
  EXPECT_THROW(compareHandles(Eigen::VectorXi::Constant(3, 2), Eigen::VectorXi::Zero(3), 2), Error);
  EXPECT_THROW(compareHandles(Eigen::VectorXi::Zero(3), Eigen::VectorXi::Constant(3, -2), 2), Error);
}
