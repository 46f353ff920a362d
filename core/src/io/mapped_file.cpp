#include "mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <system_error>

#include "skinning/error.h"

namespace skinning::io {

namespace detail {

FileBytes readFileBytes(const std::filesystem::path& path, const std::string& name, bool populate) {
  // An ifstream opens a directory without complaint and reads nothing from it,
  // which readers would take for an empty file.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(name, 0, "is a directory, expected a file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileError(name, 0, "cannot open file");
  struct stat info {};
  if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode) && info.st_size > 0) {
    const std::size_t size = static_cast<std::size_t>(info.st_size);
    void* address = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | (populate ? MAP_POPULATE : 0), fd, 0);
    ::close(fd);
    if (address == MAP_FAILED) throw FileError(name, 0, "cannot map file into memory");
    ::madvise(address, size, MADV_SEQUENTIAL);
    return {std::shared_ptr<const void>(address, [size](const void* a) { ::munmap(const_cast<void*>(a), size); }),
            std::string_view(static_cast<const char*>(address), size)};
  }
  ::close(fd);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(name, 0, "cannot open file");
  std::ostringstream buffer;
  if (in.peek() != std::ifstream::traits_type::eof()) buffer << in.rdbuf();
  if (in.bad()) throw FileError(name, 0, "read error");
  auto content = std::make_shared<const std::string>(std::move(buffer).str());
  const std::string_view bytes(*content);
  return {std::move(content), bytes};
}

}  // namespace detail

}  // namespace skinning::io
