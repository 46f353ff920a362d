#pragma once
// Loads plugin libraries (skinning_plugin_*.so) at run time with dlopen.
//
// Search path, in order (a plugin name already loaded is refused as a duplicate):
//   1. the directories in the environment variable SKINNING_PLUGIN_PATH (':'-separated)
//   2. <directory of the executable>/plugins and the executable's directory
//   3. the build tree's plugin directory (compiled in)
// A library that is not a complete ELF shared library (e.g. truncated by an
// interrupted copy), fails to load, lacks the entry point, was built against
// another SKINNING_PLUGIN_API_VERSION or throws while registering is recorded in
// failures() (file and reason) and skipped; the others still load. So is a
// library that registers a name already taken, or has the file name of one
// already loaded: the first one on the search path wins, and the reason says so.
//
// Objects created by a plugin, and exceptions it threw, must be destroyed before
// the manager, which closes the libraries in its destructor: hosts create the
// manager outside the try block that reports errors.
#include <filesystem>
#include <string>
#include <vector>

#include "skinning/plugin/registry.h"

namespace skinning {

// Empty if `file` looks like a complete ELF shared library for this machine
// (header, and every program and section header's file range inside the file);
// otherwise the reason it must not be mapped.
std::string checkElfLibrary(const std::filesystem::path& file);

struct PluginLoadFailure {
  std::string file;
  std::string reason;
};

class PluginManager {
 public:
  PluginManager() = default;
  ~PluginManager();
  PluginManager(const PluginManager&) = delete;
  PluginManager& operator=(const PluginManager&) = delete;

  // Loads from the default search path described above.
  void loadDefaultPaths();
  // Loads every skinning_plugin_*.so in the directory (sorted by name).
  void loadDirectory(const std::filesystem::path& directory);
  // Loads one library; returns false (and records a failure) if it was refused.
  bool loadLibrary(const std::filesystem::path& file);

  Registry& registry() { return registry_; }
  const Registry& registry() const { return registry_; }
  const std::vector<PluginLoadFailure>& failures() const { return failures_; }
  const std::vector<std::string>& libraries() const { return libraryFiles_; }

  static std::vector<std::filesystem::path> defaultSearchPath();
  // The folder holding libskinning_core.so itself (found with dladdr), e.g.
  // <prefix>/lib after installation; empty if unknown.
  static std::filesystem::path coreLibraryDirectory();

 private:
  Registry registry_;
  std::vector<void*> handles_;
  std::vector<std::string> libraryFiles_;
  std::vector<PluginLoadFailure> failures_;
};

}  // namespace skinning
