#pragma once
// All-or-nothing output files, and checks of output paths before any work.
//
// writeFileAtomically(path, write) lets `write` fill a stream that goes to a
// temporary file in the same folder (".NAME.partial-PID-N"); the file is then
// flushed, synced and closed, every step checked, and renamed over `path`. If any
// step fails (full disk, file-size limit, an exception thrown by `write`) the
// temporary is removed and a previous file at `path` is left untouched; a failed
// write, flush, sync or rename is an Error naming the path and the reason, and
// an exception thrown by `write` itself reaches the caller unchanged (it says
// what the writer was doing; tests/core/test_output_file.cpp). Targets that exist and are not regular files
// (/dev/null, /dev/full, a FIFO) are written in place, still checked to the end.
//
// Every writer of the project (OBJ, DMAT, skeleton, GIF, PNG) goes through it.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace skinning::io {

void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);
// Same, for bytes already in memory (e.g. an encoded image).
void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes);

// Throws Error unless a file can be written at `path`: it is not a directory, its
// folder exists, is a folder and is writable. Hosts call it before any work.
void checkWritableFile(const std::filesystem::path& path);

// Throws Error unless `directory` is a writable folder, or can be created (it does
// not exist and its nearest existing ancestor is a writable folder).
void checkWritableDirectory(const std::filesystem::path& directory);

// A folder that holds the files of exactly one run (frames of an animation).
//
//   OutputFolder out(dir, "frame_", ".obj"); // checks and locks dir, makes a hidden stage
//   for (...) out.write(name, writer);      // each file written in full into the stage
//   out.commit();                           // makes the new run the folder's content and
//                                           // removes the files of earlier runs (prefix*suffix)
//
// Until commit() nothing in `dir` changes (the stage is hidden, see below);
// destroying an uncommitted OutputFolder (a failed run) removes the stage and
// leaves `dir` as it was. Files and folders in `dir` whose names are not
// prefix*suffix (and prefix*suffix entries that are not regular files) are never
// changed: they keep their content, inode and times.
//
// All or nothing, also under kill -9 at any instant. The commit is one system
// call: the stage is a sibling of `dir` (".DIR.partial-PID-N" in dir's parent,
// with dir's permission bits and group) that holds the complete new content of
// `dir`: the new files plus hard links of every entry of `dir` the run does not
// own; renameat2(RENAME_EXCHANGE) then swaps the stage and `dir`, and the old
// content (now under the stage's name) is deleted. A reader of `dir` sees the
// old run or the new one, never a mix. Entries that cannot be hard-linked
// (sub-folders, or a file system that refuses the link) are renamed into the
// stage just before the swap, their names journaled in ".DIR.partial-PID-N.moved"
// first; for those a reader can miss them for the microseconds until the swap,
// and a kill in that window is undone by the next run (moved back).
// Why a swap and not a manifest: the frames are read by viewers and scripts that
// know nothing of a manifest; only a swap makes the switch atomic for them.
//
// Staged files are not fsync'ed one by one; commit() calls syncfs once on the
// stage's file system before the swap (or the journal), so the new run is on
// disk before it becomes the folder's content.
//
// Concurrent writers: the constructor takes flock(LOCK_EX|LOCK_NB) on `dir`
// itself (and on the stage, which becomes `dir`), held until the object dies. A
// second OutputFolder of the same folder, in this or another process, is refused
// at once with an Error "DIR: another run is writing to this folder" (no waiting:
// a command line run would otherwise hang behind a stuck one). No lock file is
// created in `dir`. Where flock is not supported (some network file systems) the
// run goes on unlocked.
//
// Recovery: every constructor, once it holds the lock, cleans up after killed
// runs of this folder: stages of the names above (and ".partial-PID-N" stages
// inside `dir`) are removed, entries journaled as moved are put back, and an
// interrupted journaled commit (below) is rolled forward. Unlocked, only stages
// whose process is gone are touched.
//
// Journaled commit, the weaker fallback: when the swap is not possible -- `dir`
// has no writable parent, is a mount point, belongs to another user, is this
// process's working folder (a shell in it would be left in a deleted folder),
// the stage cannot get its group, or the file system refuses RENAME_EXCHANGE
// (EINVAL/ENOSYS, e.g. some FUSE and network file systems) -- the stage is
// ".partial-PID-N" inside `dir`, commit() first writes the list of renames and
// removals into the stage (".skinning-commit", synced) and then does them one
// by one. A kill during those renames leaves a mix visible in `dir` until the
// next OutputFolder of `dir` (of any pattern) starts and rolls the journal
// forward; readers that do not go through OutputFolder can see that mix.
class OutputFolder {
 public:
  OutputFolder(std::filesystem::path directory, std::string ownedPrefix, std::string ownedSuffix);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& directory() const { return directory_; }
  // Writes `name` (a plain file name prefix*suffix) into the stage.
  void write(const std::string& name, const std::function<void(std::ostream&)>& writer);
  // Makes the staged files the folder's run; returns the number of stale files removed.
  int commit();
  // True when commit() will swap the folder in one step (false: journaled commit).
  bool swapsAtCommit() const { return exchange_; }

 private:
  void recover();
  void recoverStage(const std::filesystem::path& stage);
  int commitByJournal();
  void closeLocks();

  std::filesystem::path directory_, real_, stage_;
  std::string prefix_, suffix_;
  std::vector<std::string> written_;
  bool committed_ = false, created_ = false, exchange_ = false, journaled_ = false;
  int lock_ = -1, stageLock_ = -1;
};

// Test hook: when set, called at each step of OutputFolder's writing and commit
// ("write" after each staged file, "link", "move", "exchange" just before the
// swap, "exchanged", "delete" per old entry removed, "journal", "rename",
// "remove"), so tests can kill the process there. Not for normal use.
using OutputStepHook = void (*)(const char* step);
void setOutputStepHook(OutputStepHook hook);

// Bytes available to an unprivileged writer on the file system holding `path`
// (or its nearest existing ancestor); -1 when unknown.
long long availableBytes(const std::filesystem::path& path);

}  // namespace skinning::io
