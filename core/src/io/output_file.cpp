#include "skinning/io/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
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

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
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
    error = writeAndClose(fd, true, write);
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
}  // namespace

OutputFolder::OutputFolder(fs::path directory, std::string ownedPrefix, std::string ownedSuffix)
    : directory_(std::move(directory)), prefix_(std::move(ownedPrefix)), suffix_(std::move(ownedSuffix)) {
  if (prefix_.empty() && suffix_.empty()) throw Error("OutputFolder: a prefix or suffix is needed");
  checkWritableDirectory(directory_);
  std::error_code ec;
  created_ = !fs::exists(directory_, ec);
  fs::create_directories(directory_, ec);
  if (ec) throw Error(directory_.string() + ": cannot create the folder: " + ec.message());
  for (int attempt = 0; attempt < 100; ++attempt) {
    stage_ = directory_ / (".partial-" + std::to_string(::getpid()) + "-" + std::to_string(temporaryCounter++));
    if (fs::create_directory(stage_, ec)) return;
    if (ec) throw Error(directory_.string() + ": cannot create a staging folder: " + ec.message());
  }
  throw Error(directory_.string() + ": cannot create a staging folder");
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  if (committed_) return;
  fs::remove_all(stage_, ec);
  if (created_) fs::remove(directory_, ec);  // only if still empty
}

void OutputFolder::write(const std::string& name, const std::function<void(std::ostream&)>& writer) {
  if (committed_) throw Error(directory_.string() + ": output folder already committed");
  if (!owned(name, prefix_, suffix_) || name.find('/') != std::string::npos)
    throw Error("output file name '" + name + "' is not " + prefix_ + "*" + suffix_);
  writeFileAtomically(stage_ / name, writer);
  written_.push_back(name);
}

int OutputFolder::commit() {
  std::error_code ec;
  // Move the new files in, each one an atomic rename over any older file.
  for (const auto& name : written_) {
    fs::rename(stage_ / name, directory_ / name, ec);
    if (ec) throw Error((directory_ / name).string() + ": cannot move the finished file into place: " + ec.message());
  }
  committed_ = true;
  fs::remove_all(stage_, ec);
  // Remove what earlier runs wrote and this one did not.
  const std::set<std::string> current(written_.begin(), written_.end());
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(directory_, ec)) {
    const std::string name = entry.path().filename().string();
    if (owned(name, prefix_, suffix_) && !current.count(name) && entry.is_regular_file(ec)) {
      fs::remove(entry.path(), ec);
      if (!ec) ++removed;
    }
  }
  return removed;
}

}  // namespace skinning::io
