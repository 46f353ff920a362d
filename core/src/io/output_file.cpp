#include "skinning/io/output_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <streambuf>
#include <vector>

#include "skinning/error.h"

namespace skinning::io {
namespace fs = std::filesystem;
namespace {

std::string errnoText(int error) { return error ? std::strerror(error) : "unknown error"; }

// A stream buffer over a POSIX file descriptor that remembers the first write
// error (errno), so the caller can say why a write failed (ENOSPC, EFBIG, ...).
class FdStreambuf : public std::streambuf {
 public:
  explicit FdStreambuf(int fd) : fd_(fd), buffer_(1 << 16) { setp(buffer_.data(), buffer_.data() + buffer_.size()); }
  int error() const { return error_; }
  bool flushAll() { return drain() && error_ == 0; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n > static_cast<std::streamsize>(buffer_.size())) {  // large blocks go straight to the file
      if (!drain() || !writeAll(s, static_cast<std::size_t>(n))) return 0;
      return n;
    }
    return std::streambuf::xsputn(s, n);
  }

 private:
  bool drain() {
    const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return writeAll(buffer_.data(), n);
  }
  bool writeAll(const char* data, std::size_t n) {
    if (error_) return false;
    while (n > 0) {
      const ssize_t written = ::write(fd_, data, n);
      if (written < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      if (written == 0) {
        error_ = ENOSPC;
        return false;
      }
      data += written;
      n -= static_cast<std::size_t>(written);
    }
    return true;
  }
  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

// Runs `write` into fd and checks everything up to close(). Returns 0 or an errno;
// exceptions of `write` propagate (after the descriptor is closed).
int writeAndClose(int fd, bool sync, const std::function<void(std::ostream&)>& write) {
  FdStreambuf buffer(fd);
  int error = 0;
  try {
    std::ostream out(&buffer);
    write(out);
    out.flush();
    if (!buffer.flushAll() || !out) error = buffer.error() ? buffer.error() : EIO;
  } catch (...) {
    ::close(fd);
    throw;
  }
  if (!error && sync && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) error = errno;
  if (::close(fd) != 0 && !error) error = errno;
  return error;
}

std::atomic<unsigned> temporaryCounter{0};

}  // namespace

namespace {
void writeFile(const fs::path& path, const std::function<void(std::ostream&)>& write, bool sync);
}

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  writeFile(path, write, true);
}

namespace {
// sync false: the file is not fsync'ed (OutputFolder syncs its stage once, at commit).
void writeFile(const fs::path& path, const std::function<void(std::ostream&)>& write, bool sync) {
  const std::string target = path.string();
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) throw Error(target + ": is a directory, cannot write a file there");
    // A device or FIFO: there is nothing to rename over, write it in place.
    const int fd = ::open(target.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw Error(target + ": cannot open for writing: " + errnoText(errno));
    if (const int error = writeAndClose(fd, false, write)) throw Error(target + ": write failed: " + errnoText(error));
    return;
  }
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  int fd = -1;
  fs::path temporary;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    std::string name = ".";  // built with += : GCC 12 warns falsely (-Wrestrict) on "." + string
    name += path.filename().string();
    name += ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(temporaryCounter++);
    temporary = folder / name;
    // 0666 filtered by the umask, as for any new file.
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST)
      throw Error(target + ": cannot create a file in " + folder.string() + ": " + errnoText(errno));
  }
  if (fd < 0) throw Error(target + ": cannot create a temporary file in " + folder.string());
  int error = 0;
  try {
    error = writeAndClose(fd, sync, write);
  } catch (...) {
    ::unlink(temporary.c_str());
    throw;
  }
  if (error) {
    ::unlink(temporary.c_str());
    throw Error(target + ": write failed: " + errnoText(error) + " (the previous file, if any, is unchanged)");
  }
  if (::rename(temporary.c_str(), target.c_str()) != 0) {
    error = errno;
    ::unlink(temporary.c_str());
    throw Error(target + ": cannot move the finished file into place: " + errnoText(error));
  }
}
}  // namespace

void writeFileAtomically(const fs::path& path, const std::string& bytes) {
  writeFileAtomically(path,
                      [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

void checkWritableFile(const fs::path& path) {
  const std::string target = path.string();
  if (target.empty()) throw Error("output path is empty");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(target + ": is a directory, expected a file name");
  if (fs::exists(path, ec) && ::access(target.c_str(), W_OK) != 0)
    throw Error(target + ": not writable: " + errnoText(errno));
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) return;  // a device such as /dev/null
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::exists(folder, ec)) throw Error(target + ": folder " + folder.string() + " does not exist");
  if (!fs::is_directory(folder, ec)) throw Error(target + ": " + folder.string() + " is not a folder");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw Error(target + ": cannot write in folder " + folder.string() + ": " + errnoText(errno));
}

void checkWritableDirectory(const fs::path& directory) {
  const std::string target = directory.string();
  if (target.empty()) throw Error("output folder is empty");
  std::error_code ec;
  if (fs::exists(directory, ec)) {
    if (!fs::is_directory(directory, ec)) throw Error(target + ": exists and is not a folder");
    if (::access(target.c_str(), W_OK | X_OK) != 0)
      throw Error(target + ": cannot write in this folder: " + errnoText(errno));
    return;
  }
  fs::path ancestor = fs::absolute(directory, ec).lexically_normal();
  while (!ancestor.empty() && !fs::exists(ancestor, ec)) {
    if (ancestor == ancestor.parent_path()) break;
    ancestor = ancestor.parent_path();
  }
  if (!fs::is_directory(ancestor, ec))
    throw Error(target + ": cannot be created: " + ancestor.string() + " is not a folder");
  if (::access(ancestor.c_str(), W_OK | X_OK) != 0)
    throw Error(target + ": cannot be created in " + ancestor.string() + ": " + errnoText(errno));
}

long long availableBytes(const fs::path& path) {
  std::error_code ec;
  fs::path existing = fs::absolute(path, ec).lexically_normal();
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path())
    existing = existing.parent_path();
  struct statvfs vfs {};
  if (::statvfs(existing.c_str(), &vfs) != 0) return -1;
  return static_cast<long long>(vfs.f_bavail) * static_cast<long long>(vfs.f_frsize);
}

// ---- OutputFolder -----------------------------------------------------------

namespace {
bool owned(const std::string& name, const std::string& prefix, const std::string& suffix) {
  return name.size() >= prefix.size() + suffix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
         name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
}

OutputStepHook stepHook = nullptr;
void step(const char* what) {
  if (stepHook) stepHook(what);
}

constexpr const char* kJournal = ".skinning-commit";

bool digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}
// `name` is lead + "PID-N"; *pid set to PID.
bool stageName(const std::string& name, const std::string& lead, long* pid) {
  if (name.size() <= lead.size() || name.compare(0, lead.size(), lead) != 0) return false;
  const std::string rest = name.substr(lead.size());
  const auto dash = rest.find('-');
  if (dash == std::string::npos || !digits(rest.substr(0, dash)) || !digits(rest.substr(dash + 1))) return false;
  *pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
  return true;
}

bool present(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0;
}
bool sameInode(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }

std::vector<std::string> readLines(const fs::path& file) {
  std::vector<std::string> lines;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}
void writeLines(const fs::path& file, const std::vector<std::string>& lines) {
  writeFileAtomically(file, [&](std::ostream& out) {
    for (const auto& line : lines) out << line << '\n';
  });
}

void syncFolder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// flock(LOCK_EX|LOCK_NB) on the folder itself; -1 when the file system has no
// flock. The folder may be swapped by a run committing between open and flock:
// then the lock is on the old folder and is taken again on the new one.
int lockFolder(const fs::path& dir) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT) {  // a failed run that had made it removed it again: make it anew
      std::error_code ec;
      fs::create_directories(dir, ec);
      continue;
    }
    if (fd < 0) throw Error(dir.string() + ": cannot open the folder: " + errnoText(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      ::close(fd);
      if (error == EWOULDBLOCK)
        throw Error(dir.string() + ": another run is writing to this folder (it is locked); try again when it is done");
      return -1;  // ENOLCK, EOPNOTSUPP, ...: no locks here
    }
    struct stat held {
    }, now{};
    if (::fstat(fd, &held) == 0 && ::stat(dir.c_str(), &now) == 0 && sameInode(held, now)) return fd;
    ::close(fd);
  }
  throw Error(dir.string() + ": cannot lock the folder (it keeps being replaced)");
}

int exchange(const fs::path& a, const fs::path& b) {
#if defined(SYS_renameat2)
#ifndef RENAME_EXCHANGE
#define RENAME_EXCHANGE (1 << 1)
#endif
  if (::syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0) return 0;
  return errno;
#else
  (void)a;
  (void)b;
  return ENOSYS;
#endif
}

// Does the journal of `stage` (lines "+NAME": move NAME from the stage into dir,
// "-NAME": remove dir's regular file NAME); finished steps are skipped.
void applyJournal(const fs::path& stage, const fs::path& dir, const std::vector<std::string>& lines) {
  for (const auto& line : lines) {
    const std::string name = line.substr(1);
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") continue;
    if (line[0] == '+') {
      if (!present(stage / name)) continue;  // moved already
      if (::rename((stage / name).c_str(), (dir / name).c_str()) != 0)
        throw Error((dir / name).string() + ": cannot move the finished file into place: " + errnoText(errno));
      step("rename");
    } else if (line[0] == '-') {
      struct stat st {};
      if (::lstat((dir / name).c_str(), &st) == 0 && S_ISREG(st.st_mode)) ::unlink((dir / name).c_str());
      step("remove");
    }
  }
}
}  // namespace

void setOutputStepHook(OutputStepHook hook) { stepHook = hook; }

OutputFolder::OutputFolder(fs::path directory, std::string ownedPrefix, std::string ownedSuffix)
    : directory_(std::move(directory)), prefix_(std::move(ownedPrefix)), suffix_(std::move(ownedSuffix)) {
  if (prefix_.empty() && suffix_.empty()) throw Error("OutputFolder: a prefix or suffix is needed");
  checkWritableDirectory(directory_);
  std::error_code ec;
  created_ = !fs::exists(directory_, ec);
  fs::create_directories(directory_, ec);
  if (ec) throw Error(directory_.string() + ": cannot create the folder: " + ec.message());
  bool locked = false;  // refused: the folder is another run's, even if this one made it
  try {
    real_ = fs::canonical(directory_, ec);
    if (ec) throw Error(directory_.string() + ": cannot resolve the folder: " + ec.message());
    lock_ = lockFolder(real_);
    locked = true;
    recover();
    // The swap needs a writable parent on the same file system, a folder of ours
    // that is not the working folder.
    const fs::path parent = real_.parent_path();
    struct stat d {
    }, p{}, cwd{};
    exchange_ = parent != real_ && ::stat(real_.c_str(), &d) == 0 && ::stat(parent.c_str(), &p) == 0 &&
                d.st_dev == p.st_dev && d.st_uid == ::geteuid() && ::access(parent.c_str(), W_OK | X_OK) == 0 &&
                !(::stat(".", &cwd) == 0 && sameInode(cwd, d));
    for (int attempt = 0; attempt < 100 && stage_.empty(); ++attempt) {
      const std::string tail = ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(temporaryCounter++);
      std::string sibling = ".";  // += : GCC 12 warns falsely (-Wrestrict) on "." + string
      sibling += real_.filename().string();
      sibling += tail;
      const fs::path candidate = exchange_ ? parent / sibling : real_ / tail;
      if (::mkdir(candidate.c_str(), 0700) == 0) {
        stage_ = candidate;
      } else if (errno != EEXIST) {
        throw Error(directory_.string() + ": cannot create a staging folder: " + errnoText(errno));
      }
    }
    if (stage_.empty()) throw Error(directory_.string() + ": cannot create a staging folder");
    if (exchange_) {
      // The stage becomes the folder: give it the folder's mode and group, and lock it.
      struct stat st {};
      if (::chown(stage_.c_str(), static_cast<uid_t>(-1), d.st_gid) != 0 ||
          ::chmod(stage_.c_str(), d.st_mode & 07777) != 0 || ::stat(stage_.c_str(), &st) != 0 ||
          st.st_gid != d.st_gid) {
        ::rmdir(stage_.c_str());
        stage_.clear();
        exchange_ = false;
        for (int attempt = 0; attempt < 100 && stage_.empty(); ++attempt) {
          const fs::path candidate =
              real_ / (".partial-" + std::to_string(::getpid()) + "-" + std::to_string(temporaryCounter++));
          if (::mkdir(candidate.c_str(), 0700) == 0) stage_ = candidate;
        }
        if (stage_.empty()) throw Error(directory_.string() + ": cannot create a staging folder");
      } else if (lock_ >= 0) {
        stageLock_ = ::open(stage_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (stageLock_ >= 0) ::flock(stageLock_, LOCK_EX | LOCK_NB);
      }
    }
  } catch (...) {
    if (!stage_.empty()) fs::remove_all(stage_, ec);
    if (created_ && locked) fs::remove(directory_, ec);  // only if still empty
    closeLocks();
    throw;
  }
}

void OutputFolder::closeLocks() {
  if (stageLock_ >= 0) ::close(stageLock_);
  if (lock_ >= 0) ::close(lock_);
  stageLock_ = lock_ = -1;
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  if (!committed_ && !journaled_) {  // a written journal is rolled forward by the next run
    fs::remove_all(stage_, ec);
    fs::remove(fs::path(stage_.string() + ".moved"), ec);
  }
  if (created_ && !committed_) fs::remove(directory_, ec);  // only if still empty; while locked
  closeLocks();
}

// Removes what killed runs of this folder left; run while holding the lock.
void OutputFolder::recover() {
  std::error_code ec;
  const auto gone = [&](long pid) {
    return lock_ >= 0 || (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH);
  };
  std::vector<fs::path> stages;
  long pid = 0;
  for (const auto& entry : fs::directory_iterator(real_, ec)) {
    const std::string name = entry.path().filename().string();
    if (stageName(name, ".partial-", &pid) && entry.is_directory(ec) && !entry.is_symlink(ec) && gone(pid))
      stages.push_back(entry.path());
  }
  const fs::path parent = real_.parent_path();
  if (parent != real_ && ::access(parent.c_str(), W_OK | X_OK) == 0) {
    std::string lead = ".";
    lead += real_.filename().string();
    lead += ".partial-";
    for (const auto& entry : fs::directory_iterator(parent, ec)) {
      std::string name = entry.path().filename().string();
      const bool moved = name.size() > 6 && name.compare(name.size() - 6, 6, ".moved") == 0;
      if (moved) name.resize(name.size() - 6);
      if (!stageName(name, lead, &pid) || !gone(pid)) continue;
      if (!moved && entry.is_directory(ec) && !entry.is_symlink(ec)) stages.push_back(entry.path());
      if (moved && !present(parent / name)) fs::remove(entry.path(), ec);  // its stage is gone already
    }
  }
  for (const auto& stage : stages) recoverStage(stage);
}

void OutputFolder::recoverStage(const fs::path& stage) {
  std::error_code ec;
  if (present(stage / kJournal)) applyJournal(stage, real_, readLines(stage / kJournal));  // roll forward
  const fs::path moved(stage.string() + ".moved");
  if (present(moved)) {  // the swap did not happen: put back what was moved into the stage
    for (const auto& name : readLines(moved))
      if (name.find('/') == std::string::npos && present(stage / name) && !present(real_ / name))
        if (::rename((stage / name).c_str(), (real_ / name).c_str()) != 0)
          throw Error((real_ / name).string() + ": cannot restore it from " + stage.string() + ": " + errnoText(errno));
    fs::remove(moved, ec);
  }
  fs::remove_all(stage, ec);
}

void OutputFolder::write(const std::string& name, const std::function<void(std::ostream&)>& writer) {
  if (committed_) throw Error(directory_.string() + ": output folder already committed");
  if (!owned(name, prefix_, suffix_) || name.find('/') != std::string::npos || name == kJournal)
    throw Error("output file name '" + name + "' is not " + prefix_ + "*" + suffix_);
  writeFile(stage_ / name, writer, false);
  written_.push_back(name);
  step("write");
}

int OutputFolder::commit() {
  if (committed_) throw Error(directory_.string() + ": output folder already committed");
  {  // The staged files reach the disk before they become the folder's run: one
     // syncfs for all of them (an fsync per file costs ~5 ms each here).
    const int fd = ::open(stage_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    const int error = fd < 0 ? errno : ::syncfs(fd) == 0 ? 0 : errno;
    if (fd >= 0) ::close(fd);
    if (error) throw Error(directory_.string() + ": cannot sync the new files: " + errnoText(error));
  }
  if (!exchange_) return commitByJournal();
  std::error_code ec;
  const std::set<std::string> current(written_.begin(), written_.end());
  std::vector<std::string> moving;
  int removed = 0;
  fs::directory_iterator entries(real_, ec);
  if (ec) throw Error(directory_.string() + ": cannot list the folder: " + ec.message());
  for (const auto& entry : entries) {
    const std::string name = entry.path().filename().string();
    struct stat st {};
    if (::lstat(entry.path().c_str(), &st) != 0) continue;  // gone meanwhile
    if (current.count(name)) {
      if (S_ISDIR(st.st_mode)) throw Error(entry.path().string() + ": is a folder, cannot replace it by a file");
      continue;  // replaced by the new file
    }
    if (owned(name, prefix_, suffix_) && S_ISREG(st.st_mode)) {
      ++removed;  // an earlier run's file: not carried over
      continue;
    }
    if (!S_ISDIR(st.st_mode) && ::linkat(AT_FDCWD, entry.path().c_str(), AT_FDCWD, (stage_ / name).c_str(), 0) == 0) {
      step("link");
      continue;
    }
    moving.push_back(name);
  }
  const fs::path movedList(stage_.string() + ".moved");
  std::vector<std::string> moved;
  const auto putBack = [&] {
    for (const auto& name : moved) ::rename((stage_ / name).c_str(), (real_ / name).c_str());
    moved.clear();
    fs::remove(movedList, ec);
  };
  bool swapped = false;
  if (!moving.empty()) writeLines(movedList, moving);
  bool movable = true;
  for (const auto& name : moving) {
    if (::rename((real_ / name).c_str(), (stage_ / name).c_str()) != 0) {
      movable = false;  // e.g. a folder of another user: commit by journal instead
      break;
    }
    moved.push_back(name);
    step("move");
  }
  if (movable) {
    step("exchange");
    const int error = exchange(stage_, real_);
    swapped = error == 0;
    if (!swapped && error != EINVAL && error != ENOSYS && error != ENOTSUP && error != EXDEV && error != EPERM &&
        error != EBUSY) {
      putBack();
      throw Error(directory_.string() + ": cannot swap in the new run: " + errnoText(error));
    }
  }
  if (!swapped) {
    putBack();
    return commitByJournal();
  }
  committed_ = true;
  step("exchanged");
  syncFolder(real_.parent_path());
  fs::remove(movedList, ec);
  // The old content is now under the stage's name.
  std::vector<fs::path> old;
  for (const auto& entry : fs::directory_iterator(stage_, ec)) old.push_back(entry.path());
  for (const auto& path : old) {
    fs::remove_all(path, ec);
    step("delete");
  }
  fs::remove(stage_, ec);
  return removed;
}

// The weaker commit: a journal, then the renames one by one (see the header).
int OutputFolder::commitByJournal() {
  std::error_code ec;
  const std::set<std::string> current(written_.begin(), written_.end());
  std::vector<std::string> lines;
  for (const auto& name : written_) lines.push_back("+" + name);
  for (const auto& entry : fs::directory_iterator(real_, ec)) {
    const std::string name = entry.path().filename().string();
    if (owned(name, prefix_, suffix_) && !current.count(name) && entry.is_regular_file(ec) && !entry.is_symlink(ec))
      lines.push_back("-" + name);
  }
  // Entries the swap path may have linked into a stage in the parent are not ours to move.
  for (const auto& entry : fs::directory_iterator(stage_, ec)) {
    const std::string name = entry.path().filename().string();
    if (!current.count(name)) fs::remove_all(entry.path(), ec);
  }
  writeLines(stage_ / kJournal, lines);
  syncFolder(stage_);
  journaled_ = true;
  step("journal");
  applyJournal(stage_, real_, lines);
  committed_ = true;
  syncFolder(real_);
  fs::remove_all(stage_, ec);
  return static_cast<int>(lines.size() - written_.size());
}

}  // namespace skinning::io
