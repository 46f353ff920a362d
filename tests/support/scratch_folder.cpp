#include "scratch_folder.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <stdlib.h>

namespace skinning::test {
namespace fs = std::filesystem;

ScratchFolder::ScratchFolder(std::string_view tag) {
  std::string pattern = (fs::temp_directory_path() / ("skinning_" + std::string(tag) + "_XXXXXX")).string();
  if (!::mkdtemp(pattern.data()))
    throw std::runtime_error("cannot create a scratch folder " + pattern + ": " + std::strerror(errno));
  path_ = pattern;
  fs::permissions(path_, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                             fs::perms::others_exec);
}

ScratchFolder::~ScratchFolder() {
  std::error_code ec;
  fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
  for (auto it = fs::recursive_directory_iterator(path_, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    std::error_code entryError;
    if (it->is_directory(entryError) && !it->is_symlink(entryError))
      fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, entryError);
  }
  fs::remove_all(path_, ec);
}

fs::path ScratchFolder::write(const fs::path& name, std::string_view content) const {
  const fs::path file = path_ / name;
  std::ofstream out(file, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write the scratch file " + file.string());
  return file;
}

}  // namespace skinning::test
