#include "mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "skinning/error.h"
#include "skinning/io/text_reader.h"

namespace skinning::io {

namespace detail {

FileBytes readFileBytes(const std::filesystem::path& path, const std::string& name, bool populate) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) throw FileError(name, 0, "cannot open file");
  // An ifstream opens a directory without complaint and reads nothing from it,
  // which readers would take for an empty file.
  if (S_ISDIR(info.st_mode)) throw FileError(name, 0, "is a directory, expected a file");
  const bool regular = S_ISREG(info.st_mode);
  // A FIFO without a writer would block open() forever: open it without
  // waiting (then it reads as empty), and read the rest blocking as usual.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (regular ? 0 : O_NONBLOCK));
  if (fd < 0) throw FileError(name, 0, "cannot open file");
  if (regular && ::fstat(fd, &info) == 0 && info.st_size > 0) {
    const std::size_t size = static_cast<std::size_t>(info.st_size);
    void* address = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | (populate ? MAP_POPULATE : 0), fd, 0);
    ::close(fd);
    if (address == MAP_FAILED) throw FileError(name, 0, "cannot map file into memory");
    ::madvise(address, size, MADV_SEQUENTIAL);
    return {std::shared_ptr<const void>(address, [size](const void* a) { ::munmap(const_cast<void*>(a), size); }),
            std::string_view(static_cast<const char*>(address), size)};
  }
  if (!regular) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  auto content = std::make_shared<std::string>();
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      throw FileError(name, 0, std::string("read error (") + std::strerror(errno) + ")");
    }
    if (n == 0) break;
    if (!regular && content->size() + static_cast<std::size_t>(n) > kSpecialFileLimit) {
      ::close(fd);
      throw FileError(name, 0,
                      "is not a regular file (a pipe or device) and gives more than " +
                          std::to_string(kSpecialFileLimit >> 20) + " MiB; only regular files are read beyond that");
    }
    content->append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  const std::string_view bytes(*content);
  return {std::shared_ptr<const void>(content), bytes};
}

}  // namespace detail

std::string readInputFile(const std::filesystem::path& path, const std::string& name) {
  const detail::FileBytes file = detail::readFileBytes(path, name.empty() ? path.string() : name);
  return std::string(file.bytes);
}

}  // namespace skinning::io
