// All-or-nothing outputs (io/output_file.h): writeFileAtomically leaves either
// the complete new file or the old one, never a part or a temporary, also
// while other threads read and rewrite it; OutputFolder changes nothing until
// commit() and then replaces exactly the files of its pattern; the checks of
// output paths.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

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

// Stages of an OutputFolder: ".partial-*" inside the folder, ".NAME.partial-*" beside it.
bool isStage(const std::string& name) { return name.find(".partial-") != std::string::npos; }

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
    // (inside the folder, or beside it when the commit swaps the folder).
    auto now = listing(out);
    int stages = 0;
    for (auto it = now.begin(); it != now.end();)
      if (it->first.rfind(".partial-", 0) == 0 && it->second == "<folder>") {
        ++stages;
        it = now.erase(it);
      } else {
        ++it;
      }
    for (const auto& [name, content] : listing(dir.path()))
      if (name.rfind(".frames.partial-", 0) == 0 && content == "<folder>") ++stages;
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

// ---- all or nothing under kill -9, locks, recovery ---------------------------

namespace {

// Everything under `folder`, recursively: relative name -> content (folders
// "<folder>", symbolic links "-> target").
std::map<std::string, std::string> tree(const fs::path& folder) {
  std::map<std::string, std::string> out;
  for (auto it = fs::recursive_directory_iterator(folder); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = fs::relative(it->path(), folder).string();
    if (it->is_symlink())
      out[name] = "-> " + fs::read_symlink(it->path()).string();
    else
      out[name] = it->is_directory() ? "<folder>" : readFile(it->path());
  }
  return out;
}

std::string frameName(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.obj", i);
  return name;
}

// The folder an earlier run left: `count` frames "old i" and entries it does not own.
void earlierRun(const fs::path& out, int count) {
  fs::create_directories(out / "sub" / "deeper");
  for (int i = 0; i < count; ++i) std::ofstream(out / frameName(i)) << "old " << i;
  std::ofstream(out / "notes.txt") << "mine";
  std::ofstream(out / "other.obj") << "not frame_";
  std::ofstream(out / "sub" / "frame_0000.obj") << "in a sub-folder";
  std::ofstream(out / "sub" / "deeper" / "x.txt") << "deep";
  fs::create_directory(out / "frame_folder.obj");  // of the pattern, but a folder: kept
  fs::create_symlink("notes.txt", out / "link");
}

std::map<std::string, std::string> notOwned(const std::map<std::string, std::string>& all) {
  std::map<std::string, std::string> out;
  for (const auto& [name, content] : all)
    if (!(name.rfind("frame_", 0) == 0 && name.size() == 14 && content != "<folder>")) out[name] = content;
  return out;
}
std::map<std::string, std::string> ownedOnly(const std::map<std::string, std::string>& all) {
  std::map<std::string, std::string> out;
  for (const auto& [name, content] : all)
    if (name.rfind("frame_", 0) == 0 && name.size() == 14 && content != "<folder>") out[name] = content;
  return out;
}
std::map<std::string, std::string> frames(int count, const char* word) {
  std::map<std::string, std::string> out;
  for (int i = 0; i < count; ++i) out[frameName(i)] = word + std::string(" ") + std::to_string(i);
  return out;
}

int stepsTaken = 0, killAtStep = -1;
void killAtHook(const char*) {
  if (++stepsTaken == killAtStep) ::raise(SIGKILL);
}

// In a child process: a run of `count` frames "new i" into `out`, killed at its
// `killAt`-th step (never when -1), from inside `out` when `fromInside` (which
// makes the commit journaled). The number of steps goes to `stepsFile`.
// Returns true when the child was killed.
bool runInChild(const fs::path& out, int count, int killAt, bool fromInside, const fs::path& stepsFile) {
  const pid_t child = ::fork();
  if (child == 0) {
    if (fromInside && ::chdir(out.c_str()) != 0) ::_exit(4);
    stepsTaken = 0;
    killAtStep = killAt;
    io::setOutputStepHook(killAtHook);
    try {
      io::OutputFolder run(out, "frame_", ".obj");
      if (run.swapsAtCommit() == fromInside) ::_exit(5);
      for (int i = 0; i < count; ++i) run.write(frameName(i), [&](std::ostream& s) { s << "new " << i; });
      run.commit();
    } catch (...) {
      ::_exit(3);
    }
    std::ofstream(stepsFile) << stepsTaken;
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) return true;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  return false;
}

// Kills runs of 200 frames over an earlier run of 210 at many steps, from the
// first staged file to the last deletion after the commit, and checks the folder.
void killAtEveryStage(bool journaled) {
  const ScratchFolder dir("output");
  const fs::path out = dir / "frames", stepsFile = dir / "steps.txt";
  const int oldCount = 210, newCount = 200;
  const auto oldFrames = frames(oldCount, "old"), newFrames = frames(newCount, "new");
  // A run to completion: how many steps there are.
  earlierRun(out, oldCount);
  const auto others = notOwned(tree(out));
  ASSERT_FALSE(runInChild(out, newCount, -1, journaled, stepsFile));
  const int steps = std::stoi(readFile(stepsFile));
  EXPECT_EQ(ownedOnly(tree(out)), newFrames);
  EXPECT_EQ(notOwned(tree(out)), others);
  std::vector<int> killPoints = {1, newCount / 2, newCount};
  for (int k = newCount + 1; k <= std::min(steps, newCount + 12); ++k) killPoints.push_back(k);
  for (int k = newCount + 13; k < steps; k += 23) killPoints.push_back(k);
  killPoints.push_back(steps);
  int oldSeen = 0, newSeen = 0, mixedBeforeRecovery = 0;
  for (const int k : killPoints) {
    SCOPED_TRACE("killed at step " + std::to_string(k) + " of " + std::to_string(steps));
    fs::remove_all(out);
    earlierRun(out, oldCount);
    ASSERT_TRUE(runInChild(out, newCount, k, journaled, stepsFile));
    const auto seen = ownedOnly(tree(out));
    const bool wasOld = seen == oldFrames, wasNew = seen == newFrames;
    if (!wasOld && !wasNew) ++mixedBeforeRecovery;
    if (!journaled) {
      EXPECT_TRUE(wasOld || wasNew) << seen.size() << " frames, a mix";
    }
    // The next run (here one that writes nothing) cleans up.
    { io::OutputFolder next(out, "skeleton_", ".obj"); }
    const auto after = tree(out);
    EXPECT_EQ(notOwned(after), others) << "entries the runs do not own, after recovery";
    const auto kept = ownedOnly(after);
    EXPECT_TRUE(kept == oldFrames || kept == newFrames) << kept.size() << " frames after recovery, a mix";
    if (!journaled) {
      EXPECT_EQ(kept == newFrames, wasNew) << "recovery changed the run";
    }
    (kept == newFrames ? newSeen : oldSeen)++;
    for (const auto& [name, content] : listing(dir.path()))
      EXPECT_FALSE(isStage(name)) << name << " left beside the folder";
    for (const auto& [name, content] : after) EXPECT_FALSE(isStage(name)) << name << " left in the folder";
  }
  std::printf(
      "[ kill -9 ] %s commit: %zu kill points of %d steps: %d left the old run, %d the new, %d showed a mix "
      "before the next run's recovery, 0 after\n",
      journaled ? "journaled" : "swap", killPoints.size(), steps, oldSeen, newSeen, mixedBeforeRecovery);
  EXPECT_GT(oldSeen, 0);
  EXPECT_GT(newSeen, 0);
}

}  // namespace

TEST(OutputFolder, KillNineAtAnyStepLeavesTheOldRunOrTheNewNeverAMix) { killAtEveryStage(false); }

TEST(OutputFolder, KillNineDuringAJournaledCommitIsRolledForwardByTheNextRun) { killAtEveryStage(true); }

TEST(OutputFolder, TheCommitSwapsTheFolderKeepingWhatItDoesNotOwn) {
  const ScratchFolder dir("output");
  const fs::path out = dir / "frames";
  earlierRun(out, 5);
  ::chmod(out.c_str(), 0750);
  const auto others = notOwned(tree(out));
  struct stat notesBefore {};
  ::stat((out / "notes.txt").c_str(), &notesBefore);
  {
    io::OutputFolder run(out, "frame_", ".obj");
    EXPECT_TRUE(run.swapsAtCommit()) << "a folder of ours with a writable parent on " << out;
    for (int i = 0; i < 3; ++i) run.write(frameName(i), [&](std::ostream& s) { s << "new " << i; });
    EXPECT_EQ(run.commit(), 2);
  }
  const auto after = tree(out);
  EXPECT_EQ(ownedOnly(after), frames(3, "new"));
  EXPECT_EQ(notOwned(after), others) << "sub-folders, links, files of other names unchanged";
  struct stat notesAfter {
  }, folder{};
  ::stat((out / "notes.txt").c_str(), &notesAfter);
  EXPECT_EQ(notesAfter.st_ino, notesBefore.st_ino) << "the same file, not a copy";
  EXPECT_EQ(notesAfter.st_nlink, 1u);
  EXPECT_EQ(notesAfter.st_mtim.tv_nsec, notesBefore.st_mtim.tv_nsec);
  ::stat(out.c_str(), &folder);
  EXPECT_EQ(folder.st_mode & 07777, 0750u) << "the folder's permissions are kept";
  EXPECT_EQ(listing(dir.path()).size(), 1u) << "nothing left beside the folder";
}

TEST(OutputFolder, ASecondWriterOfTheFolderIsRefused) {
  const ScratchFolder dir("output");
  const fs::path out = dir / "frames";
  fs::create_directories(out);
  fs::create_symlink("frames", dir / "alias");
  {
    io::OutputFolder first(out, "frame_", ".obj");
    first.write(frameName(0), [](std::ostream& s) { s << "first"; });
    EXPECT_TRUE(throwsError([&] { io::OutputFolder(out, "frame_", ".obj"); }, "another run is writing to this folder"));
    EXPECT_TRUE(throwsError([&] { io::OutputFolder(dir / "alias", "skeleton_", ".obj"); },
                            "another run is writing to this folder"))
        << "any name of the folder, any pattern";
    first.commit();
    // Committed (the folder swapped) but alive: still locked.
    EXPECT_TRUE(throwsError([&] { io::OutputFolder(out, "frame_", ".obj"); }, "another run is writing to this folder"));
  }
  EXPECT_NO_THROW(io::OutputFolder(out, "frame_", ".obj"));
  EXPECT_EQ(listing(out), (std::map<std::string, std::string>{{frameName(0), "first"}}));
  // Two runs into a folder that neither found: the refused one does not remove
  // the (still empty) folder from under the other.
  const fs::path fresh = dir / "fresh";
  io::OutputFolder maker(fresh, "frame_", ".obj");
  EXPECT_TRUE(throwsError([&] { io::OutputFolder(fresh, "frame_", ".obj"); }, "another run is writing"));
  ASSERT_TRUE(fs::is_directory(fresh));
  maker.write(frameName(0), [](std::ostream& s) { s << "made"; });
  EXPECT_EQ(maker.commit(), 0);
  EXPECT_EQ(listing(fresh), (std::map<std::string, std::string>{{frameName(0), "made"}}));
}

// Two processes writing runs into one folder again and again: each run is
// refused or committed whole, and the folder always ends with one run.
TEST(OutputFolder, ConcurrentWritersNeverMixTheirFrames) {
  const ScratchFolder dir("output");
  const fs::path out = dir / "frames";
  fs::create_directories(out);
  std::vector<pid_t> children;
  for (int c = 0; c < 2; ++c) {
    const pid_t child = ::fork();
    if (child == 0) {
      int refused = 0;
      for (int k = 0; k < 15; ++k) {
        try {
          io::OutputFolder run(out, "frame_", ".obj");
          const int count = 30 + 10 * c + k;
          for (int i = 0; i < count; ++i)
            run.write(frameName(i), [&](std::ostream& s) { s << c << ' ' << k << ' ' << count; });
          run.commit();
        } catch (const Error&) {
          ++refused;
        }
      }
      ::_exit(refused);
    }
    children.push_back(child);
  }
  int refused = 0;
  for (const pid_t child : children) {
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    refused += WEXITSTATUS(status);
  }
  const auto seen = listing(out);
  ASSERT_FALSE(seen.empty());
  const std::string run = seen.begin()->second;
  const int count = std::stoi(run.substr(run.rfind(' ') + 1));
  EXPECT_EQ(static_cast<int>(seen.size()), count);
  for (const auto& [name, content] : seen) EXPECT_EQ(content, run) << name << ": frames of two runs";
  std::printf("[ concurrent ] 2 writers x 15 runs: %d refused, the folder holds one run of %d frames\n", refused,
              count);
}
