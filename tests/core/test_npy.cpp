#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "scratch_folder.h"
#include "skinning/error.h"
#include "skinning/io/npy.h"

using namespace skinning;
namespace fs = std::filesystem;
using skinning::test::ScratchFolder;

TEST(Npy, HeaderIsNumpyFormatOneAlignedTo64Bytes) {
  const std::string h = io::npyHeader(io::NpyType::Float64, {5, 1000, 3});
  EXPECT_EQ(h.size() % 64, 0u);
  EXPECT_EQ(h.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(h[6], '\x01');
  EXPECT_EQ(h[7], '\x00');
  EXPECT_EQ(static_cast<std::size_t>(static_cast<unsigned char>(h[8]) | static_cast<unsigned char>(h[9]) << 8),
            h.size() - 10);
  EXPECT_NE(h.find("{'descr': '<f8', 'fortran_order': False, 'shape': (5, 1000, 3), }"), std::string::npos);
  EXPECT_EQ(h.back(), '\n');
  EXPECT_NE(io::npyHeader(io::NpyType::Float32, {7}).find("'shape': (7,)"), std::string::npos);
}

TEST(Npy, MatricesAndFrameSequencesReadBackInCOrder) {
  Eigen::MatrixXd M(4, 3);
  M << 1, 2, 3, 4, 5, 6, -0.0, 1e-300, 7.25, 8, 9, 10;
  const ScratchFolder dir("npy");
  const fs::path path = dir / "m.npy";
  io::writeNpy(path, M);
  const io::NpyArray a = io::readNpy(path);
  ASSERT_EQ(a.shape, (std::vector<std::int64_t>{4, 3}));
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(std::memcmp(&a.values[3 * r + c], &M(r, c), 8), 0);

  const fs::path frames = dir / "f.npy";
  io::writeNpyFrames(frames, 3, 4, io::NpyType::Float32,
                     [&](std::int64_t i, Eigen::MatrixXd& V) { V = M * static_cast<double>(i + 1); });
  const io::NpyArray f = io::readNpy(frames);
  ASSERT_EQ(f.shape, (std::vector<std::int64_t>{3, 4, 3}));
  EXPECT_EQ(fs::file_size(frames), io::npyHeader(io::NpyType::Float32, {3, 4, 3}).size() + 3 * 12 * 4);
  for (int i = 0; i < 3; ++i)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(f.values[12 * i + 3 * r + c], static_cast<double>(static_cast<float>(M(r, c) * (i + 1))));
}

TEST(Npy, AFailedFrameLeavesNoFileAndBadFilesNameTheProblem) {
  const ScratchFolder dir("npy");
  const fs::path path = dir / "bad.npy";
  io::writeNpy(path, Eigen::MatrixXd::Ones(2, 3));
  const auto before = fs::file_size(path);
  EXPECT_THROW(io::writeNpyFrames(path, 2, 5, io::NpyType::Float64,
                                  [](std::int64_t i, Eigen::MatrixXd& V) { V = Eigen::MatrixXd::Zero(i ? 4 : 5, 3); }),
               Error);
  EXPECT_EQ(fs::file_size(path), before);  // the earlier file is untouched
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << io::npyHeader(io::NpyType::Float64, {2, 3}) << "12345678";  // 1 of 6 values
  }
  try {
    io::readNpy(path);
    FAIL() << "truncated data read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("8 bytes, the shape needs 48"), std::string::npos) << e.what();
  }
  fs::remove_all(path.parent_path());
}
