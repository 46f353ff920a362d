// Every reader (OBJ, .skel, .tgf, .dmat text and binary) fed truncated files, random bytes and
// mutated valid files: each call must either succeed or throw skinning::Error;
// never crash, hang or throw anything else. Seeded and bounded, so it is fast
// and reproducible; the failing input is written next to the message. One test
// (TimedMutationLoop) runs for a time budget instead of a count: about 2 s, or
// SKINNING_FUZZ_SECONDS; its inputs are the same sequence on every run, only how
// far it gets depends on the machine.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>

#include <sys/stat.h>

#include "core_test_util.h"
#include "skinning/animation.h"
#include "skinning/io/dmat.h"
#include "skinning/io/number_parsing.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/io/text_reader.h"
#include "skinning/synthetic.h"
#include "test_data.h"

using namespace skinning;
using skinning::test::ScratchFolder;
namespace fs = std::filesystem;

namespace {

enum class Outcome { Success, Error };

struct Reader {
  std::string name;
  std::string extension;
  // Reads the file; returns a count of the items read (vertices, bones, values).
  std::function<Eigen::Index(const fs::path&)> read;
  // Its seed is a binary .dmat: raw bytes after the headers, so line-ending
  // conversions corrupt it and any cut into the data must be refused.
  bool binary = false;
};

std::vector<Reader> readers() {
  return {
      {"obj", ".obj", [](const fs::path& p) { return io::readObj(p).mesh.vertexCount(); }},
      {"skel", ".skel", [](const fs::path& p) { return Eigen::Index(io::readSkel(p).boneCount()); }},
      {"tgf", ".tgf", [](const fs::path& p) { return Eigen::Index(io::readTgf(p).boneCount()); }},
      {"dmat", ".dmat", [](const fs::path& p) { return io::readDmat(p).size(); }},
      {"dmat-int", ".dmat", [](const fs::path& p) { return io::readDmatInt(p).size(); }},
      {"dmat-binary", ".dmat", [](const fs::path& p) { return io::readDmat(p).size(); }, true},
      {"dmat-int-binary", ".dmat", [](const fs::path& p) { return io::readDmatInt(p).size(); }, true},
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
Outcome feed(const Reader& r, const ScratchFolder& dir, const std::string& content, const std::string& label,
             Eigen::Index* count = nullptr) {
  // Removed first: rewriting a file in place (O_TRUNC) makes ext4 flush it to
  // disk on close, which made every input cost milliseconds of waiting.
  std::error_code ignored;
  fs::remove(dir.path() / ("input" + r.extension), ignored);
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
std::map<std::string, std::string> syntheticSeeds(const ScratchFolder& dir) {
  const SyntheticCharacter tube = makeTube(TubeOptions{.bones = 2, .ringsPerBone = 2, .sides = 3, .frames = 2});
  const Character& c = tube.character;
  io::writeObj(dir.path() / "s.obj", c.mesh.V, c.mesh.F);
  io::writeSkel(dir.path() / "s.skel", c.skeleton);
  Eigen::MatrixXd Q(4, 4);
  for (int i = 0; i < 4; ++i) Q.row(i) = quaternionToXYZW(c.animation->rotation(i / 2, i % 2));
  io::writeDmat(dir.path() / "s.dmat", Q);
  io::writeDmat(dir.path() / "h.dmat", Eigen::MatrixXi(tube.handles));
  io::writeDmatBinary(dir.path() / "sb.dmat", Q);
  io::writeDmatBinary(dir.path() / "hb.dmat", Eigen::MatrixXi(tube.handles).cast<double>());
  return {
      {"obj", "# seed\nvt 0 0\n" + skinning::test::readFile(dir.path() / "s.obj") + "f 1/1/1 2/1/1 3/1/1\n"},
      {"skel", skinning::test::readFile(dir.path() / "s.skel")},
      {"tgf", "1 0 0 0\n2 0 1 0\n3 0 2 0\n4 1 1 0\n#\n1 2 1 0\n2 3 1 0\n2 4 0 1\n#\n"},
      {"dmat", skinning::test::readFile(dir.path() / "s.dmat")},
      {"dmat-int", skinning::test::readFile(dir.path() / "h.dmat")},
      {"dmat-binary", skinning::test::readFile(dir.path() / "sb.dmat")},
      {"dmat-int-binary", skinning::test::readFile(dir.path() / "hb.dmat")},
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
  ScratchFolder dir;
  WarningCollector quiet;  // rejected faces of cut files
  const bool deep = r.name != "obj" || content.size() <= 256 * 1024;
  const std::size_t lastValue = lastTokenStart(content);
  // Binary: every cut after "0 0\n" and before the end loses header or data bytes
  // ("0 0" and "0 0\n" alone are an empty text matrix, as in libigl).
  const std::size_t binaryStart = content.find('\n') + 1;
  for (std::size_t offset : truncationOffsets(content.size(), deep, rng)) {
    const std::string prefix = content.substr(0, offset);
    const std::string where = label + " truncated at " + std::to_string(offset);
    Eigen::Index count = -1;
    const Outcome outcome = feed(r, dir, prefix, where, &count);
    if (r.extension == ".dmat" && !r.binary && offset < lastValue) {
      EXPECT_EQ(outcome, Outcome::Error) << where << ": a .dmat missing values must be refused";
    }
    if (r.binary && offset > binaryStart) {
      EXPECT_EQ(outcome, Outcome::Error) << where << ": a binary .dmat missing bytes must be refused";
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
  static const std::vector<std::string> tokens = {"nan",     "-inf",  "1e999",  "-1", "0",  "99999999",  "2147483648",
                                                  "#",       "\n",    " ",      "/",  "-",  "v 1 2 3\n", "f 1 1 3\n",
                                                  "p 0 0\n", "0 0\n", "1e-320", "+",  "..", "b"};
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

const std::string kByteOrderMark = "\xEF\xBB\xBF";

// `text` (LF line endings) with each "\n" replaced by `ending`.
std::string withLineEnding(const std::string& text, const std::string& ending) {
  std::string out;
  for (char c : text) out += c == '\n' ? ending : std::string(1, c);
  return out;
}

// The encodings a reader must take like the LF file: a byte-order mark, CRLF,
// CR only and all three endings mixed. Input: LF text. Output: (name, text) pairs,
// the LF text itself first.
std::vector<std::pair<std::string, std::string>> encodingVariants(const std::string& lf) {
  std::string mixed;
  const std::string endings[] = {"\r\n", "\r", "\n"};
  int k = 0;
  for (char c : lf) mixed += c != '\n' ? std::string(1, c) : endings[k++ % 3];
  return {{"lf", lf},
          {"bom", kByteOrderMark + lf},
          {"crlf", withLineEnding(lf, "\r\n")},
          {"cr", withLineEnding(lf, "\r")},
          {"bom-crlf", kByteOrderMark + withLineEnding(lf, "\r\n")},
          {"mixed", mixed}};
}

// The variants of encodingVariants() that `r` must read like its seed: all of them
// for text, the LF file and the byte-order mark for binary (converting the line
// endings of a binary .dmat corrupts it; the reader refuses those).
std::vector<std::pair<std::string, std::string>> variantsFor(const Reader& r, const std::string& lf) {
  auto variants = encodingVariants(lf);
  if (r.binary) variants.resize(2);
  return variants;
}

// The time-bounded loop's inputs: a fixed sequence for a fixed seed. Input i
// mutates seed file i mod n (every reader's seed in every encoding variant, in
// turn), once or stacked, and sometimes inserts a line-ending or encoding byte
// sequence on top, so the same seed always yields the same inputs in the same order.
class MutationStream {
 public:
  struct Input {
    const Reader* reader;
    std::string label;
    std::string content;
  };

  MutationStream(const std::map<std::string, std::string>& seeds, std::uint32_t seed) : rng_(seed), seed_(seed) {
    for (const auto& [name, content] : seeds)
      for (auto& [variant, text] : variantsFor(reader(name), content)) files_.push_back({&reader(name), variant, text});
  }

  std::size_t fileCount() const { return files_.size(); }

  Input next() {
    static const std::vector<std::string> extras = {
        "\r", "\r\n", "\n\r", kByteOrderMark, "\xFF\xFE",           "\xEF\xBB",
        "\t", "\v",   "+",    "+-",           std::string(1, '\0'), "1e-400"};
    const File& file = files_[index_ % files_.size()];
    std::string content = mutate(file.content, rng_);
    if (std::uniform_int_distribution<int>(0, 3)(rng_) == 0) content = mutate(content, rng_);
    if (std::uniform_int_distribution<int>(0, 2)(rng_) == 0) {
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, content.size())(rng_);
      content.insert(at, extras[std::uniform_int_distribution<std::size_t>(0, extras.size() - 1)(rng_)]);
    }
    Input input{file.reader,
                file.reader->name + "/" + file.variant + " mutation #" + std::to_string(index_) + " of seed " +
                    std::to_string(seed_),
                std::move(content)};
    ++index_;
    return input;
  }

 private:
  struct File {
    const Reader* reader;
    std::string variant;
    std::string content;
  };
  std::vector<File> files_;
  std::mt19937 rng_;
  std::uint32_t seed_;
  std::size_t index_ = 0;
};

// The time budget: SKINNING_FUZZ_SECONDS, or 2 when it is unset or empty.
// Output: the seconds; `problem` is set (and 2 returned) when the variable is
// not a non-negative number.
double fuzzSeconds(std::string& problem) {
  const char* text = std::getenv("SKINNING_FUZZ_SECONDS");
  if (!text || !*text) return 2.0;
  double seconds = 0;
  const io::NumberStatus status = io::parseDouble(text, seconds);
  if (status != io::NumberStatus::Ok)
    problem = "SKINNING_FUZZ_SECONDS: " + io::describe(status, text, false);
  else if (seconds < 0)
    problem = "SKINNING_FUZZ_SECONDS: negative: '" + std::string(text) + "'";
  return problem.empty() ? seconds : 2.0;
}

}  // namespace

TEST(TextReader, LineBreaksAndByteOrderMark) {
  // LF, CRLF and CR each end one line; "\r\r\n" and "\n\r" are two breaks; a
  // final break adds no line; a mark is skipped at the start only.
  io::TextReader r("mem", kByteOrderMark + "a\nb c\r\nd\re\r\r\nf\n\rg\n");
  std::vector<std::pair<int, std::string>> lines;
  while (r.nextLine()) {
    std::string joined;
    for (auto t : r.tokens()) joined.append(joined.empty() ? "" : "|").append(t);
    lines.emplace_back(r.lineNumber(), joined);
  }
  const std::vector<std::pair<int, std::string>> expected = {{1, "a"}, {2, "b|c"}, {3, "d"}, {4, "e"},
                                                             {5, ""},  {6, "f"},   {7, ""},  {8, "g"}};
  EXPECT_EQ(lines, expected);
  io::TextReader middle("mem", "a\n" + kByteOrderMark + "b\r");
  ASSERT_TRUE(middle.nextLine());
  ASSERT_TRUE(middle.nextLine());
  ASSERT_EQ(middle.tokens().size(), 1u);
  EXPECT_EQ(middle.tokens()[0], kByteOrderMark + "b");
  EXPECT_FALSE(middle.nextLine());
  io::TextReader onlyMark("mem", kByteOrderMark);
  EXPECT_FALSE(onlyMark.nextLine());
  EXPECT_EQ(onlyMark.lineNumber(), 0);
  io::TextReader onlyBreaks("mem", "\r\r\n\n");
  int count = 0;
  while (onlyBreaks.nextLine()) ++count;
  EXPECT_EQ(count, 3);
}

TEST(TextReader, Utf16AndDirectoriesAreRefusedAsFiles) {
  ScratchFolder dir;
  for (const std::string mark : {"\xFF\xFE", "\xFE\xFF"}) {
    EXPECT_TRUE(skinning::test::throwsFileError([&] { io::TextReader("u.txt", mark + "x"); }, "u.txt", 0,
                                                "UTF-16 text is not supported"));
    EXPECT_TRUE(skinning::test::throwsFileError([&] { io::TextReader r(dir.write("u.dmat", mark + "1 1\n0\n")); },
                                                "u.dmat", 0, "UTF-16 text is not supported"));
  }
  std::filesystem::create_directory(dir.path() / "sub.skel");
  EXPECT_TRUE(skinning::test::throwsFileError([&] { io::TextReader r(dir.path() / "sub.skel"); }, "sub.skel", 0,
                                              "is a directory, expected a file"));
  // Before the check, a directory read as an empty file; every reader now says what it is.
  for (const Reader& r : readers()) {
    SCOPED_TRACE(r.name);
    const std::filesystem::path p = dir.path() / ("folder-" + r.name + r.extension);
    std::filesystem::create_directory(p);
    EXPECT_TRUE(skinning::test::throwsFileError([&] { r.read(p); }, p.filename().string(), 0,
                                                "is a directory, expected a file"));
  }
}

TEST(ReaderRobustness, EncodingVariantsOfTheSeedsReadLikeTheSeeds) {
  ScratchFolder seedsDir, dir;
  WarningCollector quiet;
  for (const auto& [name, content] : syntheticSeeds(seedsDir)) {
    const Reader& r = reader(name);
    Eigen::Index expected = -1;
    ASSERT_EQ(feed(r, dir, content, name + " seed", &expected), Outcome::Success) << name;
    for (const auto& [variant, text] : variantsFor(r, content)) {
      Eigen::Index count = -1;
      EXPECT_EQ(feed(r, dir, text, name + "/" + variant, &count), Outcome::Success) << name << "/" << variant;
      EXPECT_EQ(count, expected) << name << "/" << variant;
    }
  }
}

TEST(ReaderRobustness, MutationStreamIsReproducible) {
  ScratchFolder seedsDir;
  const auto seeds = syntheticSeeds(seedsDir);
  MutationStream a(seeds, 16), b(seeds, 16), other(seeds, 17);
  int differences = 0;
  for (int i = 0; i < 300; ++i) {
    const MutationStream::Input x = a.next(), y = b.next(), z = other.next();
    ASSERT_EQ(x.reader, y.reader) << i;
    ASSERT_EQ(x.label, y.label) << i;
    ASSERT_EQ(x.content, y.content) << x.label;
    EXPECT_EQ(x.reader, z.reader) << i;  // the order of the seed files does not depend on the seed
    if (x.content != z.content) ++differences;
  }
  EXPECT_GT(differences, 250) << "another seed gives other inputs";
}

TEST(ReaderRobustness, TimedMutationLoop) {
  // Fixed seed, time budget: the inputs are the same sequence on every run; a
  // slow machine only stops earlier in it. At least one round over the seed files.
  std::string problem;
  const double budget = fuzzSeconds(problem);
  ASSERT_TRUE(problem.empty()) << problem;
  ScratchFolder seedsDir, dir;
  WarningCollector quiet;
  MutationStream stream(syntheticSeeds(seedsDir), 16);
  std::map<std::string, std::pair<long, long>> perReader;  // reader -> (inputs, refused)
  const auto start = std::chrono::steady_clock::now();
  const auto deadline =
      start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(budget));
  long inputs = 0;
  while (inputs < static_cast<long>(stream.fileCount()) || std::chrono::steady_clock::now() < deadline) {
    const MutationStream::Input input = stream.next();
    auto& [tried, refused] = perReader[input.reader->name];
    ++tried;
    if (feed(*input.reader, dir, input.content, input.label) == Outcome::Error) ++refused;
    ++inputs;
    if (::testing::Test::HasFailure()) break;  // the first bad input is reported; do not flood
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("inputs", std::to_string(inputs));
  RecordProperty("seconds", std::to_string(elapsed));
  std::cout << "[ fuzz     ] " << inputs << " inputs in " << elapsed << " s (budget " << budget
            << " s, SKINNING_FUZZ_SECONDS):";
  for (const auto& [name, counts] : perReader)
    std::cout << " " << name << " " << counts.first << " (" << counts.second << " refused)";
  std::cout << std::endl;
  for (const auto& [name, counts] : perReader) {
    EXPECT_GT(counts.second, 0) << name << ": some mutations must be refused";
  }
  EXPECT_EQ(perReader.size(), readers().size()) << "every reader was fed";
}

TEST(ReaderRobustness, TruncatedSyntheticFiles) {
  ScratchFolder dir;
  std::mt19937 rng(11);
  for (const auto& [name, content] : syntheticSeeds(dir)) {
    SCOPED_TRACE(name);
    checkTruncations(reader(name), content, "synthetic " + name, rng);
    // Every offset of a small file.
    ScratchFolder scratch;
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
      if (ext == ".obj" && (file == "rest.obj" || file == "eg0.obj"))
        kind = "obj";
      else if (ext == ".skel")
        kind = "skel";
      else if (ext == ".tgf")
        kind = "tgf";
      else if (file == "handles.dmat")
        kind = "dmat-int";
      else if (ext == ".dmat")
        kind = "dmat";
      if (kind.empty()) continue;
      SCOPED_TRACE(dataset + "/" + file);
      checkTruncations(reader(kind), skinning::test::readFile(entry.path()), dataset + "/" + file, rng);
      ++files;
    }
  }
  EXPECT_GE(files, 5 * static_cast<int>(names.size()));  // rest.obj, rest.skel, pose, rootpos, handles
}

TEST(ReaderRobustness, RandomBytes) {
  ScratchFolder dir;
  WarningCollector quiet;
  std::mt19937 rng(13);
  for (const Reader& r : readers()) {
    int errors = 0;
    for (int i = 0; i < 300; ++i) {
      // Binary readers: every other input behind the "0 0" marker, so the random
      // bytes reach the second header and the data.
      const std::string input = (r.binary && i % 2 ? "0 0\n" : "") + randomBytes(rng, 600);
      if (feed(r, dir, input, r.name + " random input #" + std::to_string(i)) == Outcome::Error) ++errors;
    }
    // The OBJ reader skips statements it does not know, so random bytes often
    // read as an empty mesh; the other formats have no such statements.
    if (r.name != "obj") {
      EXPECT_GT(errors, 200) << r.name << ": random bytes are mostly refused";
    }
  }
}

TEST(ReaderRobustness, MutatedValidFiles) {
  ScratchFolder seedsDir, dir;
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
  ScratchFolder dir;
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
    fs::remove(dir.path() / "pose.dmat");  // see feed()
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

// Inputs that are not regular files: a FIFO without a writer reads as empty at
// once (it used to block open() forever), /dev/zero is refused at the special-
// file limit instead of read until memory runs out, and a folder is refused.
// (A pipe with a writer, e.g. `--pose <(cat eg0.dmat)`, is read in full.)
TEST(ReaderRobustness, SpecialFilesNeitherHangNorRunAway) {
  const ScratchFolder dir("special_files");
  const fs::path fifo = dir / "pipe.dmat";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(io::readInputFile(fifo), "");
  try {
    io::readDmat(fifo);
    ADD_FAILURE() << "an empty FIFO is not a matrix";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("empty file"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  if (fs::exists("/dev/zero")) {
    try {
      io::readDmat("/dev/zero");
      ADD_FAILURE() << "/dev/zero was read";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("gives more than 256 MiB"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(io::readInputFile(dir.path()), FileError);
}
