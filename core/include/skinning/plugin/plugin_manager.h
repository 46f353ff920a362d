#pragma once
// Loads plugin libraries (skinning_plugin_*.so) at run time with dlopen.
//
// Search path, in order (a plugin name already loaded is refused as a duplicate):
//   1. the directories in the environment variable SKINNING_PLUGIN_PATH (':'-separated)
//   2. <directory of the executable>/plugins and the executable's directory
//   3. the build tree's plugin directory (compiled in)
// A library that fails to load, lacks the entry point, was built against another
// SKINNING_PLUGIN_API_VERSION or throws while registering is recorded in
// failures() (file and reason) and skipped; the others still load.
//
// Objects created by a plugin must be destroyed before the manager, which closes
// the libraries in its destructor.
#include <filesystem>
#include <string>
#include <vector>

#include "skinning/plugin/registry.h"

namespace skinning {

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

 private:
  Registry registry_;
  std::vector<void*> handles_;
  std::vector<std::string> libraryFiles_;
  std::vector<PluginLoadFailure> failures_;
};

}  // namespace skinning
