// Every reader (OBJ, .skel, .tgf, .dmat) fed truncated files, random bytes and
// mutated valid files: each call must either succeed or throw skinning::Error;
// never crash, hang or throw anything else. Seeded and bounded, so it is fast
// and reproducible; the failing input is written next to the message.
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "core_test_util.h"
#include "skinning/animation.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using skinning::test::TempDir;
namespace fs = std::filesystem;

namespace {

enum class Outcome { Success, Error };

struct Reader {
  std::string name;
  std::string extension;
  // Reads the file; returns a count of the items read (vertices, bones, values).
  std::function<Eigen::Index(const fs::path&)> read;
};

std::vector<Reader> readers() {
  return {
      {"obj", ".obj", [](const fs::path& p) { return io::readObj(p).mesh.vertexCount(); }},
      {"skel", ".skel", [](const fs::path& p) { return Eigen::Index(io::readSkel(p).boneCount()); }},
      {"tgf", ".tgf", [](const fs::path& p) { return Eigen::Index(io::readTgf(p).boneCount()); }},
      {"dmat", ".dmat", [](const fs::path& p) { return io::readDmat(p).size(); }},
      {"dmat-int", ".dmat", [](const fs::path& p) { return io::readDmatInt(p).size(); }},
  };
}

const Reader& reader(const std::string& name) {
  static const std::vector<Reader> all = readers();
  for (const auto& r : all)
    if (r.name == name) return r;
  throw std::logic_error("no reader " + name);
}

// Runs the reader on `content`; records a test failure (with a printable copy of
// the input) unless it succeeds or throws skinning::Error.
Outcome feed(const Reader& r, const TempDir& dir, const std::string& content, const std::string& label,
             Eigen::Index* count = nullptr) {
  const fs::path p = dir.write("input" + r.extension, content);
  try {
    const Eigen::Index n = r.read(p);
    if (count) *count = n;
    return Outcome::Success;
  } catch (const Error&) {
    return Outcome::Error;
  } catch (const std::exception& e) {
    ADD_FAILURE() << r.name << " reader threw a non-skinning exception (" << e.what() << ") on " << label
                  << "; input: " << ::testing::PrintToString(content.substr(0, 300));
  } catch (...) {
    ADD_FAILURE() << r.name << " reader threw a non-exception on " << label;
  }
  return Outcome::Error;
}

// Small valid files of every format (always available, no dataset needed).
std::map<std::string, std::string> syntheticSeeds(const TempDir& dir) {
  const SyntheticCharacter tube = makeTube(TubeOptions{.bones = 2, .ringsPerBone = 2, .sides = 3, .frames = 2});
  const Character& c = tube.character;
  io::writeObj(dir.path() / "s.obj", c.mesh.V, c.mesh.F);
  io::writeSkel(dir.path() / "s.skel", c.skeleton);
  Eigen::MatrixXd Q(4, 4);
  for (int i = 0; i < 4; ++i) Q.row(i) = quaternionToXYZW(c.animation->rotation(i / 2, i % 2));
  io::writeDmat(dir.path() / "s.dmat", Q);
  io::writeDmat(dir.path() / "h.dmat", Eigen::MatrixXi(tube.handles));
  return {
      {"obj", "# seed\nvt 0 0\n" + skinning::test::readFile(dir.path() / "s.obj") + "f 1/1/1 2/1/1 3/1/1\n"},
      {"skel", skinning::test::readFile(dir.path() / "s.skel")},
      {"tgf", "1 0 0 0\n2 0 1 0\n3 0 2 0\n4 1 1 0\n#\n1 2 1 0\n2 3 1 0\n2 4 0 1\n#\n"},
      {"dmat", skinning::test::readFile(dir.path() / "s.dmat")},
      {"dmat-int", skinning::test::readFile(dir.path() / "h.dmat")},
  };
}

// Offsets to truncate a file of n bytes at: every offset of the header region
// and a spread over the first 32 KB; with `deep`, also a spread over the whole
// file and its last bytes (each of those parses most of the file).
std::vector<std::size_t> truncationOffsets(std::size_t n, bool deep, std::mt19937& rng) {
  std::vector<std::size_t> offsets;
  if (n == 0) return offsets;
  for (std::size_t i = 0; i < std::min<std::size_t>(n, 48); ++i) offsets.push_back(i);
  std::uniform_int_distribution<std::size_t> early(0, std::min<std::size_t>(n, 32768) - 1);
  for (int i = 0; i < 12; ++i) offsets.push_back(early(rng));
  if (!deep) return offsets;
  std::uniform_int_distribution<std::size_t> any(0, n - 1);
  for (int i = 0; i < 3; ++i) offsets.push_back(any(rng));
  for (std::size_t k = 1; k <= 3 && k <= n; ++k) offsets.push_back(n - k);
  return offsets;
}

std::size_t countLinesStartingWith(const std::string& text, const std::string& prefix) {
  std::size_t count = 0, pos = 0;
  while (pos < text.size()) {
    if (text.compare(pos, prefix.size(), prefix) == 0) ++count;
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;
    pos = nl + 1;
  }
  return count;
}

// Start of the last whitespace-separated token.
std::size_t lastTokenStart(const std::string& text) {
  std::size_t end = text.find_last_not_of(" \t\r\n");
  if (end == std::string::npos) return 0;
  const std::size_t start = text.find_last_of(" \t\r\n", end);
  return start == std::string::npos ? 0 : start + 1;
}

// Truncates `content` at many offsets and checks each outcome against what the
// prefix holds. Large OBJ files (whose complete reading the integration tests
// cover) are only cut in their first 32 KB, to keep the suite fast.
void checkTruncations(const Reader& r, const std::string& content, const std::string& label, std::mt19937& rng) {
  TempDir dir;
  WarningCollector quiet;  // rejected faces of cut files
  const bool deep = r.name != "obj" || content.size() <= 256 * 1024;
  const std::size_t lastValue = lastTokenStart(content);
  for (std::size_t offset : truncationOffsets(content.size(), deep, rng)) {
    const std::string prefix = content.substr(0, offset);
    const std::string where = label + " truncated at " + std::to_string(offset);
    Eigen::Index count = -1;
    const Outcome outcome = feed(r, dir, prefix, where, &count);
    if (r.extension == ".dmat" && offset < lastValue) {
      EXPECT_EQ(outcome, Outcome::Error) << where << ": a .dmat missing values must be refused";
    }
    if (outcome != Outcome::Success) continue;
    if (r.name == "obj") {
      EXPECT_EQ(count, static_cast<Eigen::Index>(countLinesStartingWith(prefix, "v "))) << where;
    }
    if (r.name == "skel") {
      EXPECT_EQ(count, static_cast<Eigen::Index>(countLinesStartingWith(prefix, "b "))) << where;
    }
  }
  // The whole file reads.
  if (deep) {
    EXPECT_EQ(feed(r, dir, content, label + " (complete)"), Outcome::Success) << label;
  }
}

std::string randomBytes(std::mt19937& rng, std::size_t maxLength) {
  // Half the time arbitrary bytes, half the time bytes from the readers' alphabet
  // (digits, signs, keywords, separators) so that parsing gets past the first token.
  static const std::string alphabet = "0123456789012345 \n\n\t\r.-+eEvfbp#/naiNI";
  std::uniform_int_distribution<std::size_t> length(0, maxLength);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1);
  const bool text = byte(rng) & 1;
  std::string s(length(rng), '\0');
  for (auto& c : s) c = text ? alphabet[pick(rng)] : static_cast<char>(byte(rng));
  return s;
}

std::string mutate(std::string s, std::mt19937& rng) {
  static const std::vector<std::string> tokens = {"nan", "-inf", "1e999", "-1", "0", "99999999", "2147483648",
                                                  "#",   "\n",   " ",     "/",  "-", "v 1 2 3\n", "f 1 1 3\n",
                                                  "p 0 0\n", "0 0\n", "1e-320", "+", "..", "b"};
  std::uniform_int_distribution<int> count(1, 4), kind(0, 4), byte(0, 255);
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    std::uniform_int_distribution<std::size_t> at(0, s.size());
    const std::size_t pos = at(rng);
    switch (kind(rng)) {
      case 0:  // flip a byte
        if (pos < s.size()) s[pos] = static_cast<char>(byte(rng));
        break;
      case 1:  // delete a range
        s.erase(pos, std::uniform_int_distribution<std::size_t>(1, 16)(rng));
        break;
      case 2:  // duplicate a range
        s.insert(pos, s.substr(pos, std::uniform_int_distribution<std::size_t>(1, 40)(rng)));
        break;
      default:  // insert a token readers have opinions about
        s.insert(pos, tokens[std::uniform_int_distribution<std::size_t>(0, tokens.size() - 1)(rng)]);
        break;
    }
  }
  return s;
}

}  // namespace

TEST(ReaderRobustness, TruncatedSyntheticFiles) {
  TempDir dir;
  std::mt19937 rng(11);
  for (const auto& [name, content] : syntheticSeeds(dir)) {
    SCOPED_TRACE(name);
    checkTruncations(reader(name), content, "synthetic " + name, rng);
    // Every offset of a small file.
    TempDir scratch;
    WarningCollector quiet;
    for (std::size_t offset = 0; offset < content.size(); ++offset)
      feed(reader(name), scratch, content.substr(0, offset), name + " truncated at " + std::to_string(offset));
  }
}

TEST(ReaderRobustness, TruncatedDatasetFiles) {
  const auto names = skinning::test::availableDatasets();
  if (names.empty())
    GTEST_SKIP() << "no dataset found in " << skinning::test::sharedDataDir() << " (is ../shared beside the checkout?)";
  std::mt19937 rng(12);
  int files = 0;
  for (const auto& dataset : names) {
    const fs::path dir = skinning::test::sharedDataDir() / dataset;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string file = entry.path().filename().string();
      const std::string ext = entry.path().extension().string();
      std::string kind;
      if (ext == ".obj" && (file == "rest.obj" || file == "eg0.obj")) kind = "obj";
      else if (ext == ".skel") kind = "skel";
      else if (ext == ".tgf") kind = "tgf";
      else if (file == "handles.dmat") kind = "dmat-int";
      else if (ext == ".dmat") kind = "dmat";
      if (kind.empty()) continue;
      SCOPED_TRACE(dataset + "/" + file);
      checkTruncations(reader(kind), skinning::test::readFile(entry.path()), dataset + "/" + file, rng);
      ++files;
    }
  }
  EXPECT_GE(files, 5 * static_cast<int>(names.size()));  // rest.obj, rest.skel, pose, rootpos, handles
}

TEST(ReaderRobustness, RandomBytes) {
  TempDir dir;
  WarningCollector quiet;
  std::mt19937 rng(13);
  for (const Reader& r : readers()) {
    int errors = 0;
    for (int i = 0; i < 300; ++i)
      if (feed(r, dir, randomBytes(rng, 600), r.name + " random input #" + std::to_string(i)) == Outcome::Error)
        ++errors;
    // The OBJ reader skips statements it does not know, so random bytes often
    // read as an empty mesh; the other formats have no such statements.
    if (r.name != "obj") {
      EXPECT_GT(errors, 200) << r.name << ": random bytes are mostly refused";
    }
  }
}

TEST(ReaderRobustness, MutatedValidFiles) {
  TempDir seedsDir, dir;
  WarningCollector quiet;
  std::mt19937 rng(14);
  for (const auto& [name, content] : syntheticSeeds(seedsDir)) {
    const Reader& r = reader(name);
    ASSERT_EQ(feed(r, dir, content, name + " seed"), Outcome::Success) << name;
    int errors = 0;
    for (int i = 0; i < 400; ++i)
      if (feed(r, dir, mutate(content, rng), name + " mutation #" + std::to_string(i)) == Outcome::Error) ++errors;
    EXPECT_GT(errors, 0) << name << ": some mutations must be refused";
  }
}

TEST(ReaderRobustness, AnimationLoadOnMutatedPoses) {
  // The animation loader adds its own checks (row counts, zero quaternions).
  TempDir dir;
  const SyntheticCharacter tube = makeTube(TubeOptions{.bones = 2, .frames = 3});
  const Animation& a = *tube.character.animation;
  Eigen::MatrixXd Q(6, 4);
  for (int i = 0; i < 6; ++i) Q.row(i) = quaternionToXYZW(a.rotation(i / 2, i % 2));
  io::writeDmat(dir.path() / "seed.dmat", Q);
  const std::string seed = skinning::test::readFile(dir.path() / "seed.dmat");
  std::mt19937 rng(15);
  WarningCollector quiet;  // non-unit quaternions from mutations warn
  int successes = 0;
  for (int i = 0; i < 300; ++i) {
    const auto p = dir.write("pose.dmat", mutate(seed, rng));
    try {
      const Animation loaded = Animation::load(tube.character.skeleton, p, {});
      ASSERT_EQ(loaded.boneCount(), 2);
      for (int l = 0; l < loaded.frameCount(); ++l)
        for (int b = 0; b < 2; ++b) ASSERT_NEAR(loaded.rotation(l, b).norm(), 1.0, 1e-12);
      ++successes;
    } catch (const Error&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "Animation::load threw a non-skinning exception: " << e.what();
    }
  }
  EXPECT_GT(successes, 0);
}
