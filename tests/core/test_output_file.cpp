// All-or-nothing outputs (io/output_file.h): writeFileAtomically leaves either
// the complete new file or the old one, never a part or a temporary, also
// while other threads read and rewrite it; OutputFolder changes nothing until
// commit() and then replaces exactly the files of its pattern; the checks of
// output paths.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core_test_util.h"
#include "skinning/error.h"
#include "skinning/io/output_file.h"

using namespace skinning;
using skinning::test::readFile;
using skinning::test::ScratchFolder;
using skinning::test::throwsError;
namespace fs = std::filesystem;

namespace {

// Name -> content of every entry of a folder (sub-folders as "<folder>").
std::map<std::string, std::string> listing(const fs::path& folder) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(folder))
    out[e.path().filename().string()] = e.is_directory() ? "<folder>" : readFile(e.path());
  return out;
}

// `count` bytes of a pattern that depends on `seed`, so two contents never agree.
std::string pattern(std::size_t count, int seed) {
  std::string s(count, '\0');
  for (std::size_t i = 0; i < count; ++i) s[i] = static_cast<char>('a' + (i * 7 + static_cast<std::size_t>(seed)) % 26);
  return s;
}

}  // namespace

TEST(WriteFileAtomically, WritesEveryByteInSmallAndLargePieces) {
  const ScratchFolder dir("output");
  const fs::path file = dir / "out.bin";
  // Single characters, short strings and blocks larger than the 64 KiB buffer, with NUL bytes.
  std::string expected;
  io::writeFileAtomically(file, [&](std::ostream& out) {
    for (int piece = 0; piece < 40; ++piece) {
      const std::string s = piece % 5 == 4 ? pattern(70000 + static_cast<std::size_t>(piece), piece)
                                           : std::string(1 + static_cast<std::size_t>(piece) % 3, '\0') + "line\n";
      out << s;
      expected += s;
      out.put('#');
      expected += '#';
    }
  });
  EXPECT_EQ(fs::file_size(file), expected.size());
  EXPECT_EQ(readFile(file), expected);
  EXPECT_EQ(listing(dir.path()).size(), 1u) << "no temporary left";
  // The bytes overload, over the earlier file.
  const std::string bytes("\x00\x01\xff rest", 8);
  io::writeFileAtomically(file, bytes);
  EXPECT_EQ(readFile(file), bytes);
  EXPECT_EQ(listing(dir.path()).size(), 1u);
}

TEST(WriteFileAtomically, AWriterThatThrowsLeavesTheOldFileAndNoTemporary) {
  const ScratchFolder dir("output");
  const fs::path file = dir.write("result.obj", "old content\n");
  try {
    io::writeFileAtomically(file, [](std::ostream& out) {
      out << pattern(200000, 1);  // already past the buffer: bytes are in the temporary
      throw std::runtime_error("the writer gave up");
    });
    ADD_FAILURE() << "the writer's exception was swallowed";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "the writer gave up") << "the writer's own exception comes out";
  }
  EXPECT_EQ(readFile(file), "old content\n");
  EXPECT_EQ(listing(dir.path()), (std::map<std::string, std::string>{{"result.obj", "old content\n"}}));
  // Without an earlier file, a failed write creates none.
  EXPECT_THROW(io::writeFileAtomically(dir / "new.obj", [](std::ostream&) { throw Error("no"); }), Error);
  EXPECT_FALSE(fs::exists(dir / "new.obj"));
  EXPECT_EQ(listing(dir.path()).size(), 1u);
}

TEST(WriteFileAtomically, FailuresAreErrorsNamingThePath) {
  const ScratchFolder dir("output");
  EXPECT_TRUE(throwsError([&] { io::writeFileAtomically(dir / "missing" / "a.txt", "x"); }, "missing/a.txt"));
  EXPECT_TRUE(throwsError([&] { io::writeFileAtomically(dir.path(), "x"); }, "is a directory"));
  // A full device: written in place and reported (no temporary beside /dev/full).
  EXPECT_TRUE(throwsError([] { io::writeFileAtomically("/dev/full", pattern(100000, 2)); }, "/dev/full: write failed"));
  EXPECT_NO_THROW(io::writeFileAtomically("/dev/null", pattern(100000, 3)));
  EXPECT_TRUE(listing(dir.path()).empty());
}

// Readers never see a partial file: while two threads keep replacing the file
// with one of two complete contents, every read is one of them.
TEST(WriteFileAtomically, ConcurrentReadersSeeOnlyCompleteFiles) {
  const ScratchFolder dir("output");
  const fs::path file = dir / "frame.obj";
  const std::string contents[2] = {pattern(300000, 4), pattern(250000, 5)};
  io::writeFileAtomically(file, contents[0]);
  std::atomic<bool> done{false};
  std::atomic<int> writes{0};
  std::vector<std::thread> writers;
  for (int w = 0; w < 2; ++w)
    writers.emplace_back([&, w] {
      for (int k = 0; k < 15; ++k) {
        io::writeFileAtomically(file, contents[(w + k) % 2]);
        ++writes;
      }
    });
  int reads = 0, bad = 0;
  while (!done) {
    const std::string seen = readFile(file);
    ++reads;
    if (seen != contents[0] && seen != contents[1]) ++bad;
    if (writes == 30) done = true;
  }
  for (auto& t : writers) t.join();
  EXPECT_EQ(bad, 0) << "of " << reads << " reads";
  EXPECT_TRUE(readFile(file) == contents[0] || readFile(file) == contents[1]);
  EXPECT_EQ(listing(dir.path()).size(), 1u) << "no temporary left";
}

TEST(OutputFolder, NothingChangesBeforeCommitAndCommitReplacesTheRun) {
  const ScratchFolder dir("output");
  const fs::path out = dir / "frames";
  fs::create_directories(out);
  // An earlier run of five frames, and files the folder does not own.
  for (int i = 0; i < 5; ++i) std::ofstream(out / ("frame_" + std::to_string(i) + ".obj")) << "old " << i;
  std::ofstream(out / "notes.txt") << "mine";
  std::ofstream(out / "frame_list.txt") << "prefix but not suffix";
  std::ofstream(out / "other.obj") << "suffix but not prefix";
  const auto before = listing(out);
  {
    io::OutputFolder run(out, "frame_", ".obj");
    EXPECT_EQ(run.directory(), out);
    for (int i = 0; i < 3; ++i)
      run.write("frame_" + std::to_string(i) + ".obj", [&](std::ostream& s) { s << "new " << i; });
    // Staged only: the folder's own files are as before, plus one hidden stage.
    auto now = listing(out);
    int stages = 0;
    for (auto it = now.begin(); it != now.end();)
      if (it->first.rfind(".partial-", 0) == 0 && it->second == "<folder>") {
        ++stages;
        it = now.erase(it);
      } else {
        ++it;
      }
    EXPECT_EQ(stages, 1);
    EXPECT_EQ(now, before);
    EXPECT_EQ(run.commit(), 2) << "frame_3 and frame_4 of the earlier run";
    EXPECT_THROW(run.write("frame_9.obj", [](std::ostream& s) { s << "late"; }), Error);
  }
  const std::map<std::string, std::string> expected = {{"frame_0.obj", "new 0"},
                                                       {"frame_1.obj", "new 1"},
                                                       {"frame_2.obj", "new 2"},
                                                       {"notes.txt", "mine"},
                                                       {"frame_list.txt", "prefix but not suffix"},
                                                       {"other.obj", "suffix but not prefix"}};
  EXPECT_EQ(listing(out), expected);
}

TEST(OutputFolder, AFailedRunLeavesTheFolderAsItWas) {
  const ScratchFolder dir("output");
  const fs::path out = dir / "frames";
  fs::create_directories(out);
  for (int i = 0; i < 3; ++i) std::ofstream(out / ("frame_" + std::to_string(i) + ".obj")) << "old " << i;
  const auto before = listing(out);
  try {
    io::OutputFolder run(out, "frame_", ".obj");
    for (int i = 0; i < 5; ++i)
      run.write("frame_" + std::to_string(i) + ".obj", [&](std::ostream& s) {
        s << pattern(100000, i);
        if (i == 3) throw Error("frame 3 failed");
      });
    run.commit();
    ADD_FAILURE() << "the failing frame did not stop the run";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "frame 3 failed");
  }
  EXPECT_EQ(listing(out), before) << "old frames kept, nothing staged left";
  // A folder the run created is removed again when the run fails ...
  {
    io::OutputFolder run(dir / "fresh", "frame_", ".obj");
    EXPECT_TRUE(fs::is_directory(dir / "fresh"));
    run.write("frame_0.obj", [](std::ostream& s) { s << "x"; });
  }
  EXPECT_FALSE(fs::exists(dir / "fresh"));
  // ... and kept when it commits.
  {
    io::OutputFolder run(dir / "fresh", "frame_", ".obj");
    run.write("frame_0.obj", [](std::ostream& s) { s << "x"; });
    EXPECT_EQ(run.commit(), 0);
  }
  EXPECT_EQ(listing(dir / "fresh"), (std::map<std::string, std::string>{{"frame_0.obj", "x"}}));
}

TEST(OutputFolder, NamesOutsideThePatternAndBadFoldersAreErrors) {
  const ScratchFolder dir("output");
  io::OutputFolder run(dir.path(), "frame_", ".obj");
  EXPECT_TRUE(throwsError([&] { run.write("notes.txt", [](std::ostream&) {}); }, "is not frame_*.obj"));
  EXPECT_TRUE(throwsError([&] { run.write("frame_/../x.obj", [](std::ostream&) {}); }, "is not frame_*.obj"));
  EXPECT_THROW(io::OutputFolder(dir / "a", "", ""), Error);
  const fs::path file = dir.write("plain.txt", "x");
  EXPECT_TRUE(throwsError([&] { io::OutputFolder(file, "frame_", ".obj"); }, "exists and is not a folder"));
  EXPECT_TRUE(throwsError([&] { io::OutputFolder(file / "sub", "frame_", ".obj"); }, "is not a folder"));
}

TEST(OutputChecks, WritableFilesAndFoldersAreCheckedBeforeAnyWork) {
  const ScratchFolder dir("output");
  EXPECT_NO_THROW(io::checkWritableFile(dir / "new.obj"));
  const fs::path existing = dir.write("old.obj", "x");
  EXPECT_NO_THROW(io::checkWritableFile(existing));
  EXPECT_NO_THROW(io::checkWritableFile("/dev/null"));
  EXPECT_TRUE(throwsError([] { io::checkWritableFile(""); }, "output path is empty"));
  EXPECT_TRUE(throwsError([&] { io::checkWritableFile(dir.path()); }, "is a directory"));
  EXPECT_TRUE(throwsError([&] { io::checkWritableFile(dir / "no" / "a.obj"); }, "does not exist"));
  EXPECT_TRUE(throwsError([&] { io::checkWritableFile(existing / "a.obj"); }, "is not a folder"));
  EXPECT_NO_THROW(io::checkWritableDirectory(dir.path()));
  EXPECT_NO_THROW(io::checkWritableDirectory(dir / "new" / "nested"));
  EXPECT_TRUE(throwsError([] { io::checkWritableDirectory(""); }, "output folder is empty"));
  EXPECT_TRUE(throwsError([&] { io::checkWritableDirectory(existing); }, "exists and is not a folder"));
  EXPECT_TRUE(throwsError([&] { io::checkWritableDirectory(existing / "sub"); }, "is not a folder"));
  EXPECT_FALSE(fs::exists(dir / "new")) << "checking creates nothing";
  EXPECT_GT(io::availableBytes(dir.path()), 0);
  EXPECT_GT(io::availableBytes(dir / "not" / "yet"), 0) << "measured on the nearest existing folder";
}
