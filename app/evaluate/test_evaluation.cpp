// The evaluation harness against known answers: LBS collapses under a 180
// degree twist and DQS does not; leave-one-out on context-aware gives the table
// of docs/results.md; the report formats are complete.
#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <iterator>

#include "evaluation.h"
#include "scratch_folder.h"
#include "skinning/experiment_file.h"
#include "skinning/metrics.h"
#include "skinning/plugin/plugin_manager.h"
#include "test_data.h"

using namespace skinning;

namespace {

const Registry& registry() {
  static PluginManager plugins;
  static const bool loaded = [] {
    plugins.loadDefaultPaths();
    return true;
  }();
  (void)loaded;
  return plugins.registry();
}

bool has(std::initializer_list<const char*> deformers) {
  for (const char* d : deformers)
    if (!registry().deformers.find(d)) return false;
  return registry().weightSolvers.find("harmonic") != nullptr;
}

const evaluation::Row& find(const std::vector<evaluation::Row>& rows, const std::string& deformer,
                            const std::string& pose) {
  for (const auto& r : rows)
    if (r.deformer == deformer && r.pose == pose) return r;
  throw std::runtime_error("no row " + deformer + " / " + pose);
}

}  // namespace

// The literature's observation, measured: at a 180 degree twist LBS collapses
// the joint to its axis and loses volume; DQS keeps the cross-section and the
// volume (to within half a percent).
TEST(Evaluation, TwistOf180DegreesCollapsesLbsButNotDqs) {
  if (!has({"lbs", "dqs"})) GTEST_SKIP() << "needs the lbs, dqs and harmonic plugins";
  evaluation::Plan plan;
  plan.characters = {(test::projectDataDir() / "default").string()};
  plan.methods = methodsForDeformers({}, {{"lbs", {}}, {"dqs", {}}});
  plan.poseSets = {"stress"};
  plan.stressBones = {1};
  plan.stressSteps = 5;
  plan.selfIntersections = true;
  const auto rows = evaluation::run(registry(), plan);
  ASSERT_EQ(rows.size(), 2u * (5 + 4));
  const auto& lbs = find(rows, "lbs", "bone 1 twist 180");
  const auto& dqs = find(rows, "dqs", "bone 1 twist 180");
  EXPECT_LT(lbs.twistCollapse, 0.05) << "LBS's candy wrapper";
  EXPECT_GT(dqs.twistCollapse, 0.99);
  EXPECT_LT(lbs.volumeRatio, 0.95);
  EXPECT_NEAR(dqs.volumeRatio, 1.0, 0.005);
  EXPECT_GT(lbs.selfIntersectingFaces, 10) << "the pinched joint passes through itself";
  EXPECT_EQ(dqs.selfIntersectingFaces, 0);
  // At rest nothing collapses, for both.
  EXPECT_NEAR(find(rows, "lbs", "bone 1 twist 0").twistCollapse, 1.0, 1e-9);
  EXPECT_NEAR(find(rows, "lbs", "bone 1 twist 0").volumeRatio, 1.0, 1e-12);
  // Bends have no twist measure; every row has its timings.
  EXPECT_TRUE(std::isnan(find(rows, "dqs", "bone 1 bend 150").twistCollapse));
  for (const auto& r : rows) EXPECT_GE(r.deformMs, 0.0);
}

// The measure is taken about each slice's own centre: a deformed surface that
// drifts as a whole keeps 1 (the old measure, about the posed bone axis, read
// per-face's drift on big_vegas as a cross-section of 1.93), and shrinking the
// band's cross-sections by one factor about their centres gives that factor.
TEST(Evaluation, TwistCollapseIgnoresDriftAndMeasuresTheCrossSection) {
  const Character c = Character::load(test::projectDataDir() / "default");
  const SkeletonPose rest = forwardKinematics(c.skeleton, PoseParameters::rest(c.skeleton.boneCount()));
  const int bone = 1;
  Eigen::MatrixXd drifted = c.mesh.V;
  drifted.rowwise() += Eigen::RowVector3d(0.3, -0.2, 0.15) * boundingBoxDiagonal(c.mesh.V);
  EXPECT_NEAR(twistCollapse(c.mesh.V, drifted, c.skeleton.heads().row(bone).transpose(),
                            c.skeleton.tails().row(bone).transpose(), rest.affine[bone].leftCols<3>()),
              1.0, 1e-12);
  // Squeeze every vertex towards the bone's axis by 0.4: the vertices of one
  // slice share the axis point's neighbourhood, so each slice's spread across
  // the axis (about its centroid) shrinks by exactly 0.4.
  const Eigen::RowVector3d head = c.skeleton.heads().row(bone), tail = c.skeleton.tails().row(bone);
  const Eigen::RowVector3d axis = (tail - head).normalized();
  Eigen::MatrixXd squeezed = c.mesh.V;
  for (Eigen::Index i = 0; i < squeezed.rows(); ++i) {
    const Eigen::RowVector3d x = c.mesh.V.row(i) - head;
    const Eigen::RowVector3d along = x.dot(axis) * axis;
    squeezed.row(i) = head + along + 0.4 * (x - along);
  }
  EXPECT_NEAR(twistCollapse(c.mesh.V, squeezed, c.skeleton.heads().row(bone).transpose(),
                            c.skeleton.tails().row(bone).transpose(), rest.affine[bone].leftCols<3>()),
              0.4, 1e-12);
}

// Leave-one-out on context-aware: the errors of docs/results.md ("Leave-one-out,
// error against the held-out example", RMS / diagonal), to 1%.
TEST(Evaluation, LeaveOneOutOnContextAwareReproducesTheResultsTable) {
  if (!has({"lbs", "context"})) GTEST_SKIP() << "needs the lbs, context and harmonic plugins";
  SKINNING_REQUIRE_DATASET(c, "context-aware");
  evaluation::Plan plan;
  plan.characters = {(test::sharedDataDir() / "context-aware").string()};
  plan.methods = methodsForDeformers({}, {{"lbs", {}}, {"context", {}}});
  plan.poseSets = {"examples", "loo"};
  const auto rows = evaluation::run(registry(), plan);
  const double lbs[] = {3.99e-3, 3.66e-3, 3.42e-3, 3.67e-3}, context[] = {3.75e-3, 0.46e-3, 1.31e-3, 0.59e-3};
  for (int j = 0; j < 4; ++j) {
    const std::string eg = "eg" + std::to_string(j);
    EXPECT_NEAR(find(rows, "lbs", eg).rmsPercent / 100, lbs[j], 0.01 * lbs[j] + 5e-6) << eg;
    EXPECT_NEAR(find(rows, "context", "without " + eg).rmsPercent / 100, context[j], 0.01 * context[j] + 5e-6) << eg;
    EXPECT_LT(find(rows, "context", eg).rmsPercent, 1e-10) << "context reproduces the examples it was bound with";
  }
}

TEST(Evaluation, ReportFormats) {
  evaluation::Row row;
  row.character = "hand";
  row.deformer = "lbs";
  row.poseSet = "stress";
  row.pose = "bone \"1\"";
  row.volumeRatio = 0.5;
  const std::string csv = evaluation::toCsv({row, row});
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << "a header and two rows";
  EXPECT_NE(csv.find("\"bone \"\"1\"\"\""), std::string::npos) << "quotes doubled";
  EXPECT_NE(csv.find(",0.5,"), std::string::npos);
  const std::string json = evaluation::toJson({row});
  EXPECT_NE(json.find("\"volume_ratio\": 0.5"), std::string::npos);
  EXPECT_NE(json.find("\"rms_percent\": null"), std::string::npos) << "NaN is null";
  EXPECT_NE(evaluation::summaryTable({row}).find("| hand | lbs | stress | 1 |"), std::string::npos);
  EXPECT_THROW(evaluation::run(registry(), evaluation::Plan{}), Error);
}

// Cells run on several workers; the rows and results.csv do not depend on how many.
TEST(Evaluation, ResultsAreBitIdenticalForOneAndTwoWorkers) {
  if (!has({"lbs", "dqs", "context"})) GTEST_SKIP() << "needs the lbs, dqs, context and harmonic plugins";
  evaluation::Plan plan;
  plan.characters = {(test::projectDataDir() / "default").string()};
  plan.methods = methodsForDeformers({}, {{"lbs", {}}, {"dqs", {}}, {"context", {}}, {"lbs", {"max-influences=2"}}});
  plan.poseSets = {"stress", "examples", "loo"};
  plan.stressSteps = 3;
  plan.workers = 1;
  const auto one = evaluation::run(registry(), plan);
  plan.workers = 2;
  std::vector<std::string> messages;
  const auto two = evaluation::run(registry(), plan, [&](const std::string& m) { messages.push_back(m); });
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(evaluation::toCsv(one), evaluation::toCsv(two));
  EXPECT_EQ(messages.size(), 4u) << "one progress line per cell";
  EXPECT_NE(messages.back().find("[4/4 cells"), std::string::npos) << messages.back();
  EXPECT_NE(evaluation::timingsCsv(two).find("deform_ms"), std::string::npos);
  EXPECT_EQ(evaluation::toCsv(one).find("deform_ms"), std::string::npos) << "timings are kept out of results.csv";
}

// With a cache folder, finished cells are kept and a rerun reads them back
// instead of evaluating them again (a killed run resumes); a changed plan does
// not reuse them.
TEST(Evaluation, FinishedCellsAreReadBackAndNotRecomputed) {
  if (!has({"lbs", "dqs"})) GTEST_SKIP();
  const test::ScratchFolder scratch("evaluation");
  const std::filesystem::path cache = scratch / "cache";  // made by the run
  evaluation::Plan plan;
  plan.characters = {(test::projectDataDir() / "default").string()};
  plan.methods = methodsForDeformers({}, {{"lbs", {}}, {"dqs", {}}});
  plan.poseSets = {"stress"};
  plan.stressBones = {1};
  plan.stressSteps = 3;
  plan.cacheDir = cache;
  const auto first = evaluation::run(registry(), plan);
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(cache)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 2u) << "one file per cell";
  // Mark the lbs cell's file: the rerun must show the mark, i.e. it read the file.
  std::filesystem::path lbsFile;
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);
    if (line.find("\tlbs\t") != std::string::npos) lbsFile = f;
  }
  ASSERT_FALSE(lbsFile.empty());
  std::string text;
  {
    std::ifstream in(lbsFile);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // Field 15 of a row (0-based) is the volume ratio; replace it on the first line.
  std::size_t at = 0;
  for (int tab = 0; tab < 15; ++tab) at = text.find('\t', at) + 1;
  const std::size_t end = text.find('\t', at);
  text.replace(at, end - at, "0.125");
  std::ofstream(lbsFile) << text;
  std::vector<std::string> messages;
  const auto second = evaluation::run(registry(), plan, [&](const std::string& m) { messages.push_back(m); });
  ASSERT_EQ(second.size(), first.size());
  EXPECT_EQ(second.front().volumeRatio, 0.125) << "the cell was read back, not evaluated";
  EXPECT_EQ(evaluation::toCsv({second.begin() + 1, second.end()}), evaluation::toCsv({first.begin() + 1, first.end()}))
      << "everything else read back exactly";
  EXPECT_NE(messages.front().find("done in an earlier run"), std::string::npos) << messages.front();
  plan.stressSteps = 4;  // another plan: nothing reused
  const auto third = evaluation::run(registry(), plan);
  EXPECT_NE(third.front().volumeRatio, 0.125);
}

// The cache is keyed on what the reader read: rest.obj edited in place (same
// size, its own and its folder's modification times put back) is noticed, the
// cells are evaluated again, and the results equal a fresh run's.
TEST(Evaluation, AnInPlaceEditOfACharacterFileIsNotServedFromTheCache) {
  if (!has({"lbs", "dqs"})) GTEST_SKIP();
  namespace fs = std::filesystem;
  const test::ScratchFolder scratch("evaluation");
  const fs::path hand = scratch / "hand";
  fs::copy(test::projectDataDir() / "default", hand);
  evaluation::Plan plan;
  plan.characters = {hand.string()};
  plan.methods = methodsForDeformers({}, {{"lbs", {}}, {"dqs", {}}});
  plan.poseSets = {"stress"};
  plan.stressBones = {1};
  plan.stressSteps = 3;
  plan.cacheDir = scratch / "cache";
  const auto first = evaluation::run(registry(), plan);
  // One digit of the first vertex, written over the file in place.
  const fs::path rest = hand / "rest.obj";
  const auto folderTime = fs::last_write_time(hand), fileTime = fs::last_write_time(rest);
  std::string text;
  {
    std::ifstream in(rest, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::size_t line = text.find("\nv ") + 1;
  std::size_t digit = line + 2;
  for (int seen = 0; digit < text.size(); ++digit)
    if (std::isdigit(static_cast<unsigned char>(text[digit])) && ++seen == 3) break;
  ASSERT_LT(digit, text.find('\n', line));
  text[digit] = text[digit] == '9' ? '1' : static_cast<char>(text[digit] + 1);
  {
    std::fstream out(rest, std::ios::in | std::ios::out | std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  }
  fs::last_write_time(rest, fileTime);
  fs::last_write_time(hand, folderTime);
  ASSERT_EQ(fs::last_write_time(hand), folderTime);
  std::vector<std::string> messages;
  const auto resumed = evaluation::run(registry(), plan, [&](const std::string& m) { messages.push_back(m); });
  for (const auto& m : messages) EXPECT_EQ(m.find("done in an earlier run"), std::string::npos) << m;
  evaluation::Plan fresh = plan;
  fresh.cacheDir.clear();
  const auto expected = evaluation::run(registry(), fresh);
  EXPECT_EQ(evaluation::toCsv(resumed), evaluation::toCsv(expected)) << "the resumed run equals a fresh one";
  EXPECT_NE(evaluation::toCsv(resumed), evaluation::toCsv(first)) << "the edit changes the results";
  // Unchanged input: the cells are read back.
  messages.clear();
  const auto again = evaluation::run(registry(), plan, [&](const std::string& m) { messages.push_back(m); });
  EXPECT_EQ(evaluation::toCsv(again), evaluation::toCsv(expected));
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages.front().find("done in an earlier run"), std::string::npos) << messages.front();
}

// A character with its own weights (glTF): the reference pose set compares a
// re-skinning with the file's own skinning. LBS on the file's weights is that
// skinning; harmonic weights on the project's handles come within 1% (0.4%
// measured, see CliFormats.OwnHandlesAndHarmonicWeightsOnAnImportedCoarseCharacter).
TEST(Evaluation, ReferencePosesCompareWithTheFilesOwnSkinning) {
  const auto file = test::sharedDataDir() / "gltf" / "RiggedSimple" / "RiggedSimple.gltf";
  if (!std::filesystem::exists(file) || !registry().characterReaders.find("gltf") || !has({"lbs"}) ||
      !registry().weightSolvers.find("file"))
    GTEST_SKIP() << "needs RiggedSimple and the gltf, lbs, file and harmonic plugins";
  evaluation::Plan plan;
  plan.characters = {file.string()};
  plan.methods = {{{}, {"file", {}}, {"lbs", {}}}};
  plan.poseSets = {"reference"};
  const auto own = evaluation::run(registry(), plan);
  ASSERT_EQ(own.size(), 30u);
  for (const auto& r : own) EXPECT_LT(r.maxPercent, 1e-10) << r.pose;
  plan.methods = {{{"cylinder", {}}, {"harmonic", {}}, {"lbs", {}}}};
  const auto harmonic = evaluation::run(registry(), plan);
  double largest = 0;
  for (const auto& r : harmonic) largest = std::max(largest, r.maxPercent);
  EXPECT_GT(largest, 0.01);
  EXPECT_LT(largest, 1.0);
}

// The table of docs/formats.md ("How close automatic weights come to an
// artist's"): CesiumMan (Cesium, CC BY 4.0) re-skinned by harmonic and heat
// weights on cylinder handles, against its own skin, mean RMS and max over the clip.
TEST(Evaluation, AutomaticWeightsOnCesiumManMatchTheDocumentedTable) {
  const auto file = test::sharedDataDir() / "gltf" / "CesiumMan" / "CesiumMan.glb";
  if (!std::filesystem::exists(file) || !registry().characterReaders.find("gltf") || !has({"lbs"}) ||
      !registry().weightSolvers.find("harmonic") || !registry().weightSolvers.find("heat") ||
      !registry().handleSelectors.find("cylinder"))
    GTEST_SKIP() << "needs CesiumMan and the gltf, lbs, harmonic, heat and cylinder plugins";
  evaluation::Plan plan;
  plan.characters = {file.string()};
  plan.poseSets = {"reference"};
  struct Row {
    const char* solver;
    double rmsMean, max;  // docs/formats.md, rounded there to 3 and 2 decimals
  };
  for (const Row& row : {Row{"harmonic", 0.919, 5.25}, Row{"heat", 0.467, 4.30}}) {
    SCOPED_TRACE(row.solver);
    plan.methods = {{{"cylinder", {}}, {row.solver, {}}, {"lbs", {}}}};
    const auto rows = evaluation::run(registry(), plan);
    ASSERT_EQ(rows.size(), 30u);
    double sum = 0, largest = 0;
    for (const auto& r : rows) {
      sum += r.rmsPercent;
      largest = std::max(largest, r.maxPercent);
    }
    EXPECT_NEAR(sum / rows.size(), row.rmsMean, 0.0005);
    EXPECT_NEAR(largest, row.max, 0.005);
  }
}
