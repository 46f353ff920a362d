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
//   OutputFolder out(dir, "frame_", ".obj"); // checks dir, stages in a hidden sub-folder
//   for (...) out.write(name, writer);      // each file written in full into the stage
//   out.commit();                           // moves the files into dir and removes the
//                                           // files of earlier runs (prefix*suffix)
//
// Until commit() nothing in `dir` but the hidden stage changes; destroying an
// uncommitted OutputFolder (a failed run) removes the stage and leaves `dir` as
// it was. Files in `dir` whose names are not prefix*suffix are never touched.
class OutputFolder {
 public:
  OutputFolder(std::filesystem::path directory, std::string ownedPrefix, std::string ownedSuffix);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& directory() const { return directory_; }
  // Writes `name` (a plain file name prefix*suffix) into the stage.
  void write(const std::string& name, const std::function<void(std::ostream&)>& writer);
  // Moves the staged files into place; returns the number of stale files removed.
  int commit();

 private:
  std::filesystem::path directory_, stage_;
  std::string prefix_, suffix_;
  std::vector<std::string> written_;
  bool committed_ = false, created_ = false;
};

// Bytes available to an unprivileged writer on the file system holding `path`
// (or its nearest existing ancestor); -1 when unknown.
long long availableBytes(const std::filesystem::path& path);

}  // namespace skinning::io
