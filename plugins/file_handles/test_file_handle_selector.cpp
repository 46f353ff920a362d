#include <gtest/gtest.h>

#include <fstream>

#include "file_handle_selector.h"
#include "scratch_folder.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using skinning::test::ScratchFolder;

TEST(FileHandleSelector, ReadsReferenceHandlesOfHand) {
  SKINNING_REQUIRE_DATASET(hand, "hand");
  plugins::FileHandleSelector selector;
  const Eigen::VectorXi H = selector.select(*hand);
  ASSERT_EQ(H.size(), hand->mesh.vertexCount());
  EXPECT_EQ(H.minCoeff(), -1);
  EXPECT_LT(H.maxCoeff(), hand->skeleton.boneCount());
  EXPECT_GT((H.array() >= 0).count(), 0);
}

TEST(FileHandleSelector, ExplicitPathWithWrongSizeIsAClearError) {
  SyntheticCharacter tube = makeTube();
  const ScratchFolder dir("file_handles");
  const auto path = dir / "skinning_wrong_handles.dmat";
  std::ofstream(path) << "1 3\n0\n1\n-1\n";
  plugins::FileHandleSelector selector(path.string());
  try {
    selector.select(tube.character);
    FAIL() << "expected an error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("skinning_wrong_handles.dmat"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("expected a"), std::string::npos);
  }
}

TEST(FileHandleSelector, BoneIndexOutOfRangeIsReported) {
  SyntheticCharacter tube = makeTube();
  const ScratchFolder dir("file_handles");
  const auto path = dir / "skinning_bad_bone.dmat";
  {
    std::ofstream out(path);
    out << "1 " << tube.character.mesh.vertexCount() << "\n";
    for (Eigen::Index i = 0; i < tube.character.mesh.vertexCount(); ++i) out << (i == 5 ? 99 : -1) << "\n";
  }
  plugins::FileHandleSelector selector(path.string());
  EXPECT_THROW(selector.select(tube.character), FileError);
}
