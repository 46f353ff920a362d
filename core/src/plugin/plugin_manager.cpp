#include "skinning/plugin/plugin_manager.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <set>

#include "skinning/error.h"

namespace skinning {
namespace fs = std::filesystem;

PluginManager::~PluginManager() {
  // Factories live in the libraries: drop them before unloading.
  registry_.handleSelectors.clear();
  registry_.weightSolvers.clear();
  registry_.deformers.clear();
  for (auto it = handles_.rbegin(); it != handles_.rend(); ++it) dlclose(*it);
}

std::vector<fs::path> PluginManager::defaultSearchPath() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("SKINNING_PLUGIN_PATH")) {
    std::string list = env;
    std::size_t start = 0;
    while (start <= list.size()) {
      std::size_t end = list.find(':', start);
      if (end == std::string::npos) end = list.size();
      if (end > start) dirs.emplace_back(list.substr(start, end - start));
      start = end + 1;
    }
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path() / "plugins");
    dirs.push_back(exe.parent_path());
  }
#ifdef SKINNING_BUILD_PLUGIN_DIR
  dirs.emplace_back(SKINNING_BUILD_PLUGIN_DIR);
#endif
  return dirs;
}

void PluginManager::loadDefaultPaths() {
  std::set<fs::path> seen;
  for (const auto& dir : defaultSearchPath()) {
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(dir, ec);
    if (ec || !fs::is_directory(canonical) || !seen.insert(canonical).second) continue;
    loadDirectory(canonical);
  }
}

void PluginManager::loadDirectory(const fs::path& directory) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("skinning_plugin_", 0) == 0 && entry.path().extension() == ".so") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) loadLibrary(f);
}

bool PluginManager::loadLibrary(const fs::path& file) {
  const std::string name = file.string();
  const std::string stem = file.filename().string();
  for (const auto& loaded : libraryFiles_)
    if (fs::path(loaded).filename() == stem) return false;  // same plugin found twice on the path: first wins

  void* handle = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    failures_.push_back({name, std::string("cannot load: ") + (why ? why : "unknown dlopen error")});
    return false;
  }
  using EntryFn = const PluginEntry* (*)();
  auto entryFn = reinterpret_cast<EntryFn>(dlsym(handle, SKINNING_PLUGIN_ENTRY_SYMBOL));
  if (!entryFn) {
    failures_.push_back({name, "not a skinning plugin: no exported '" SKINNING_PLUGIN_ENTRY_SYMBOL "' function"});
    dlclose(handle);
    return false;
  }
  const PluginEntry* entry = entryFn();
  if (!entry || entry->apiVersion != SKINNING_PLUGIN_API_VERSION) {
    failures_.push_back({name, "built against plugin API version " + std::to_string(entry ? entry->apiVersion : -1) +
                                   ", this program uses version " + std::to_string(SKINNING_PLUGIN_API_VERSION) +
                                   ": rebuild the plugin"});
    dlclose(handle);
    return false;
  }
  // Register into a scratch registry first so a failing library adds nothing.
  Registry scratch;
  scratch.currentLibrary = name;
  std::string failure;
  try {
    entry->registerPlugins(scratch);
    auto checkNew = [&](const auto& list, const auto& existing, const char* kind) {
      for (const auto& p : list.all())
        if (const auto* other = existing.find(p.name))
          throw Error(std::string(kind) + " '" + p.name + "' is already provided by " + other->library);
    };
    checkNew(scratch.handleSelectors, registry_.handleSelectors, "handle selector");
    checkNew(scratch.weightSolvers, registry_.weightSolvers, "weight solver");
    checkNew(scratch.deformers, registry_.deformers, "deformer");
  } catch (const std::exception& e) {
    failure = std::string("registration failed: ") + e.what();
  } catch (...) {
    failure = "registration failed: unknown exception";
  }
  if (!failure.empty()) {
    // Unload only here, after the exception is destroyed: its type and vtable may
    // live in the library.
    failures_.push_back({name, failure});
    scratch.handleSelectors.clear();  // their code lives in the library
    scratch.weightSolvers.clear();
    scratch.deformers.clear();
    dlclose(handle);
    return false;
  }
  registry_.currentLibrary = name;
  for (const auto& p : scratch.handleSelectors.all()) registry_.add(p);
  for (const auto& p : scratch.weightSolvers.all()) registry_.add(p);
  for (const auto& p : scratch.deformers.all()) registry_.add(p);
  handles_.push_back(handle);
  libraryFiles_.push_back(name);
  return true;
}

}  // namespace skinning
