// The PLY and CSV writers of per-vertex values: the files parse back (with a
// reader written here from the PLY format description) to exactly the numbers
// written, and bad arguments are refused without leaving a file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "csv_fields.h"
#include "skinning/error.h"
#include "skinning/io/ply.h"

namespace {

using skinning::io::VertexColumn;

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("skinning_test_ply_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

double number(const std::string& token) {
  return token == "nan" ? std::numeric_limits<double>::quiet_NaN() : std::stod(token);
}

}  // namespace

TEST(Ply, WritesAsciiPlyThatParsesBackExactly) {
  Eigen::MatrixXd V(4, 3);
  V << 0.1, 0.2, 0.3, 1.0 / 3.0, -2e-7, 5.0, 1e10, 0.0, -0.0, 7, 8, 9;
  Eigen::MatrixXi F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  Eigen::VectorXd a(4), b(4);
  a << -0.125, 1.0 / 7.0, 3e-300, 2.5;
  b << 1, 2, std::numeric_limits<double>::quiet_NaN(), 4;
  const auto path = scratch("values.ply");
  skinning::io::writePly(path, V, F, {{"signed_deviation", a}, {"other", b}}, {"view 1: lbs vs rest", "unit: mesh"});

  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line) && line != "end_header") header.push_back(line);
  const std::vector<std::string> expected = {"ply",
                                             "format ascii 1.0",
                                             "comment view 1: lbs vs rest",
                                             "comment unit: mesh",
                                             "element vertex 4",
                                             "property double x",
                                             "property double y",
                                             "property double z",
                                             "property double signed_deviation",
                                             "property double other",
                                             "element face 2",
                                             "property list uchar int vertex_indices"};
  EXPECT_EQ(header, expected);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(std::getline(in, line));
    std::istringstream row(line);
    std::string t[5];
    for (auto& token : t) row >> token;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(number(t[k]), V(i, k)) << "vertex " << i;
    EXPECT_EQ(number(t[3]), a(i));
    if (i == 2)
      EXPECT_EQ(t[4], "nan");
    else
      EXPECT_EQ(number(t[4]), b(i));
  }
  for (int f = 0; f < 2; ++f) {
    ASSERT_TRUE(std::getline(in, line));
    std::istringstream row(line);
    int count = 0, i0 = 0, i1 = 0, i2 = 0;
    row >> count >> i0 >> i1 >> i2;
    EXPECT_EQ(count, 3);
    EXPECT_EQ(Eigen::RowVector3i(i0, i1, i2), F.row(f));
  }
  EXPECT_FALSE(std::getline(in, line)) << "nothing after the faces";
}

TEST(Ply, RefusesBadNamesAndShapesWithoutWriting) {
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(3, 3);
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 2;
  const auto path = scratch("refused.ply");
  std::filesystem::remove(path);
  EXPECT_THROW(skinning::io::writePly(path, V, F, {{"bad name", Eigen::VectorXd::Zero(3)}}), skinning::Error);
  EXPECT_THROW(skinning::io::writePly(path, V, F, {{"x", Eigen::VectorXd::Zero(3)}}), skinning::Error);
  EXPECT_THROW(skinning::io::writePly(path, V, F, {{"v", Eigen::VectorXd::Zero(2)}}), skinning::Error);
  F(0, 2) = 3;
  EXPECT_THROW(skinning::io::writePly(path, V, F, {}), skinning::Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Ply, CsvHasCommentsAQuotedHeaderAndExactRows) {
  Eigen::VectorXd a(3), b(3);
  a << 0.1, -1e-9, 1.0 / 3.0;
  b << 4, 5, 6;
  const auto path = scratch("values.csv");
  skinning::io::writeVertexCsv(path, {{"view 1: lbs, vs rest", a}, {"view 2", b}}, {"mode: signed"});
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "# mode: signed");
  std::getline(in, line);
  EXPECT_EQ(line, "vertex,\"view 1: lbs, vs rest\",view 2");
  EXPECT_EQ(skinning::test::csvFields(line), (std::vector<std::string>{"vertex", "view 1: lbs, vs rest", "view 2"}));
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(std::getline(in, line));
    const std::vector<std::string> row = skinning::test::csvFields(line);
    ASSERT_EQ(row.size(), 3u);
    EXPECT_EQ(std::stoi(row[0]), i);
    EXPECT_EQ(std::stod(row[1]), a(i));
    EXPECT_EQ(std::stod(row[2]), b(i));
  }
  EXPECT_FALSE(std::getline(in, line));
  EXPECT_THROW(skinning::io::writeVertexCsv(path, {{"a", a}, {"b", Eigen::VectorXd::Zero(2)}}), skinning::Error);
}
