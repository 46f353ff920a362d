// Every dataset in ../shared/data loads, and what the loader returns matches an
// independent count of the files' lines (not numbers taken from the loader).
// The numbers stated in the "Core" issue are checked as well.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/io/obj.h"
#include "test_data.h"

using namespace skinning;
namespace fs = std::filesystem;

namespace {

// What the files say, counted line by line.
struct FileFacts {
  long vertices = 0;
  std::vector<std::vector<long>> faces;  // 0-based vertex indices per `f` line
  long triangles = 0;                    // fan triangles of the `f` lines
  int bones = 0;
  int hierarchyEdges = 0;
  long poseRows = -1, poseCols = -1;        // pose.dmat header (-1: absent)
  long rootposRows = -1, rootposCols = -1;  // rootpos.dmat header
  std::vector<double> rootpos;              // its values, column-major
  long handleRows = -1;
  std::vector<std::string> examples;  // egJ names with both .obj and .dmat
  int components = 0;
};

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

long countLines(const fs::path& p, const std::string& prefix) {
  long n = 0;
  for (const auto& l : lines(p))
    if (l.rfind(prefix, 0) == 0) ++n;
  return n;
}

// Header "COLS ROWS" and the values of a text .dmat.
std::pair<long, long> dmatHeader(const fs::path& p, std::vector<double>* values = nullptr) {
  std::ifstream in(p);
  long cols = -1, rows = -1;
  in >> cols >> rows;
  if (values)
    for (double v; in >> v;) values->push_back(v);
  return {rows, cols};
}

int countComponents(long vertices, const std::vector<std::vector<long>>& faces) {
  std::vector<long> parent(static_cast<std::size_t>(vertices));
  std::iota(parent.begin(), parent.end(), 0L);
  auto find = [&](long v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const auto& f : faces)
    for (std::size_t k = 1; k < f.size(); ++k) parent[find(f[k])] = find(f[0]);
  std::set<long> roots;
  for (long v = 0; v < vertices; ++v) roots.insert(find(v));
  return static_cast<int>(roots.size());
}

FileFacts countFiles(const fs::path& dir) {
  FileFacts f;
  for (const auto& l : lines(dir / "rest.obj")) {
    if (l.rfind("v ", 0) == 0) ++f.vertices;
    if (l.rfind("f ", 0) == 0) {
      std::istringstream tokens(l.substr(2));
      std::vector<long> face;
      for (std::string t; tokens >> t;) face.push_back(std::stol(t.substr(0, t.find('/'))) - 1);
      f.triangles += static_cast<long>(face.size()) - 2;
      f.faces.push_back(std::move(face));
    }
  }
  f.components = countComponents(f.vertices, f.faces);
  if (fs::exists(dir / "rest.skel")) {
    f.bones = static_cast<int>(countLines(dir / "rest.skel", "b "));
    f.hierarchyEdges = static_cast<int>(countLines(dir / "rest.skel", "p "));
  }
  if (fs::exists(dir / "pose.dmat")) std::tie(f.poseRows, f.poseCols) = dmatHeader(dir / "pose.dmat");
  if (fs::exists(dir / "rootpos.dmat"))
    std::tie(f.rootposRows, f.rootposCols) = dmatHeader(dir / "rootpos.dmat", &f.rootpos);
  if (fs::exists(dir / "handles.dmat")) f.handleRows = dmatHeader(dir / "handles.dmat").first;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().stem().string();
    if (name.rfind("eg", 0) == 0 && e.path().extension() == ".obj" && fs::exists(dir / (name + ".dmat")))
      f.examples.push_back(name);
  }
  std::sort(f.examples.begin(), f.examples.end());
  return f;
}

const FileFacts& facts(const std::string& name) {
  static std::map<std::string, FileFacts> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, countFiles(skinning::test::sharedDataDir() / name)).first;
  return it->second;
}

std::vector<std::string> datasetNames() {
  // The datasets the project is known to ship, plus any other that is present.
  std::set<std::string> names = {"big_vegas", "context-aware", "cylinder", "doozy", "hand", "mousey", "sphere"};
  for (const auto& n : skinning::test::availableDatasets()) names.insert(n);
  return {names.begin(), names.end()};
}

std::string testName(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

class Dataset : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(Dataset, MeshCountsMatchTheFile) {
  SKINNING_REQUIRE_DATASET(c, GetParam());
  const FileFacts& f = facts(GetParam());
  EXPECT_EQ(c->mesh.vertexCount(), f.vertices) << "one vertex per `v` line, none added or dropped";
  EXPECT_EQ(c->mesh.faceCount(), f.triangles) << "every face kept";
  EXPECT_GE(c->mesh.F.minCoeff(), 0);
  EXPECT_LT(c->mesh.F.maxCoeff(), c->mesh.vertexCount());
  EXPECT_TRUE(c->mesh.V.allFinite());
  EXPECT_GT(boundingBoxDiagonal(c->mesh.V), 0.0);
  EXPECT_EQ(connectedComponents(c->mesh).count, f.components);
  // Faces in file order, with the file's indices.
  ASSERT_EQ(static_cast<long>(f.faces.size()), f.triangles) << "dataset faces are triangles";
  long mismatched = 0;
  for (std::size_t i = 0; i < f.faces.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (c->mesh.F(static_cast<Eigen::Index>(i), k) != f.faces[i][k]) ++mismatched;
  EXPECT_EQ(mismatched, 0);
}

TEST_P(Dataset, ObjReadsWithoutRejectedFaces) {
  SKINNING_REQUIRE_DATASET(c, GetParam());
  const io::ObjReadResult r = io::readObj(c->directory / "rest.obj");
  EXPECT_TRUE(r.rejectedFaces.empty()) << r.rejectedFaces.size() << " faces rejected, first at line "
                                       << (r.rejectedFaces.empty() ? 0 : r.rejectedFaces[0].line);
}

TEST_P(Dataset, SkeletonCountsMatchTheFile) {
  SKINNING_REQUIRE_DATASET(c, GetParam());
  const FileFacts& f = facts(GetParam());
  EXPECT_EQ(c->skeleton.boneCount(), f.bones);
  // Each `p` line gives one bone its parent; the others are roots.
  EXPECT_EQ(static_cast<int>(c->skeleton.roots().size()), f.bones - f.hierarchyEdges);
  EXPECT_EQ(c->skeleton.edges().rows(), f.hierarchyEdges);
  EXPECT_EQ(static_cast<int>(c->skeleton.topologicalOrder().size()), f.bones);
}

TEST_P(Dataset, AnimationCountsMatchTheFiles) {
  SKINNING_REQUIRE_DATASET(c, GetParam());
  const FileFacts& f = facts(GetParam());
  if (f.poseRows < 0) GTEST_SKIP() << GetParam() << " has no pose.dmat";
  ASSERT_TRUE(c->animation.has_value());
  EXPECT_EQ(f.poseCols, 4);
  ASSERT_EQ(f.poseRows % f.bones, 0) << "pose.dmat must hold K*L rows";
  const long frames = f.poseRows / f.bones;
  EXPECT_EQ(c->animation->frameCount(), frames);
  EXPECT_EQ(c->animation->boneCount(), f.bones);
  for (int l = 0; l < c->animation->frameCount(); ++l)
    for (int b = 0; b < f.bones; ++b) ASSERT_NEAR(c->animation->rotation(l, b).norm(), 1.0, 1e-12);
  if (f.rootposRows < 0) return;
  EXPECT_EQ(f.rootposRows, frames) << "one rootpos row per frame";
  EXPECT_EQ(f.rootposCols, 3);
  // World translation = rootpos[l] - rest head of the primary root, or none at all
  // for an all-zero file.
  const bool allZero = std::all_of(f.rootpos.begin(), f.rootpos.end(), [](double v) { return v == 0.0; });
  const Eigen::Vector3d head = c->skeleton.heads().row(c->skeleton.primaryRoot()).transpose();
  for (long l = 0; l < frames; ++l) {
    Eigen::Vector3d expected(f.rootpos[l], f.rootpos[frames + l], f.rootpos[2 * frames + l]);
    if (allZero)
      expected.setZero();
    else
      expected -= head;
    ASSERT_LT((c->animation->frame(static_cast<int>(l)).worldTranslation - expected).norm(), 1e-12) << "frame " << l;
  }
}

TEST_P(Dataset, ReferenceHandlesAreValid) {
  SKINNING_REQUIRE_DATASET(c, GetParam());
  const FileFacts& f = facts(GetParam());
  if (f.handleRows < 0) GTEST_SKIP() << GetParam() << " has no handles.dmat";
  EXPECT_EQ(f.handleRows, f.vertices);
  const Eigen::VectorXi& H = skinning::test::referenceHandles(GetParam());
  ASSERT_EQ(H.size(), c->mesh.vertexCount());
  EXPECT_GE(H.minCoeff(), -1);
  EXPECT_LT(H.maxCoeff(), c->skeleton.boneCount());
  EXPECT_GT((H.array() >= 0).count(), 0) << "some handle vertices";
}

TEST_P(Dataset, ExamplesMatchTheFiles) {
  SKINNING_REQUIRE_DATASET(c, GetParam());
  const FileFacts& f = facts(GetParam());
  ASSERT_EQ(c->examples.size(), f.examples.size());
  for (std::size_t j = 0; j < f.examples.size(); ++j) {
    const auto& e = c->examples[j];
    EXPECT_EQ(e.name, f.examples[j]);
    EXPECT_EQ(e.V.rows(), countLines(c->directory / (e.name + ".obj"), "v "));
    EXPECT_EQ(e.V.rows(), c->mesh.vertexCount()) << "same triangulation as the rest shape";
    EXPECT_EQ(static_cast<int>(e.pose.local.size()), f.bones);
    EXPECT_EQ(dmatHeader(c->directory / (e.name + ".dmat")).first, f.bones);
    EXPECT_TRUE(e.V.allFinite());
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, Dataset, ::testing::ValuesIn(datasetNames()), testName);

// The numbers stated in the issue, as a cross-check of the counting above.
TEST(DatasetFacts, HandMatchesTheIssue) {
  SKINNING_REQUIRE_DATASET(c, "hand");
  EXPECT_EQ(c->mesh.vertexCount(), 4780);
  EXPECT_EQ(c->skeleton.boneCount(), 20);
  ASSERT_TRUE(c->animation.has_value());
  EXPECT_EQ(c->animation->frameCount(), 2);
}

TEST(DatasetFacts, ContextAwareMatchesTheIssue) {
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  EXPECT_EQ(c->mesh.vertexCount(), 18453);
  EXPECT_EQ(c->skeleton.boneCount(), 28);
  EXPECT_EQ(c->skeleton.roots().size(), 3u);
  ASSERT_TRUE(c->animation.has_value());
  EXPECT_EQ(c->animation->frameCount(), 394);
  EXPECT_EQ(c->examples.size(), 4u);
}

TEST(DatasetFacts, DoozyMatchesTheIssue) {
  SKINNING_REQUIRE_DATASET(c, "doozy");
  EXPECT_EQ(c->mesh.vertexCount(), 11457);
  EXPECT_EQ(c->skeleton.boneCount(), 57);
  EXPECT_EQ(connectedComponents(c->mesh).count, 36);
}

TEST(DatasetFacts, EveryPresentDatasetLoadsWithoutError) {
  const auto names = skinning::test::availableDatasets();
  if (names.empty())
    GTEST_SKIP() << "no dataset found in " << skinning::test::sharedDataDir() << " (is ../shared beside the checkout?)";
  for (const auto& n : names) {
    SCOPED_TRACE(n);
    EXPECT_NE(skinning::test::dataset(n), nullptr);  // loaded once per process; throws on any error
  }
}
