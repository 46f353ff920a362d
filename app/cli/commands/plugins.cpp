// skinning plugins: see the usage below.
#include <iomanip>
#include <iostream>

#include "../common.h"

namespace fs = std::filesystem;

namespace skinning::cli {

// Also the first part of `skinning demo`.
int runPlugins(const Arguments&, PluginManager& plugins) {
  const Registry& r = plugins.registry();
  auto list = [](const auto& all, const char* kind) {
    for (const auto& p : all)
      std::cout << std::left << std::setw(16) << kind << std::setw(12) << p.name << p.library << '\n';
  };
  list(r.handleSelectors.all(), "handle-selector");
  list(r.weightSolvers.all(), "weight-solver");
  list(r.deformers.all(), "deformer");
  for (const auto& p : r.characterReaders.all()) {
    std::string extensions;
    for (const auto& e : p.fileExtensions) extensions += (extensions.empty() ? "" : " ") + e;
    std::cout << std::left << std::setw(16) << "reader" << std::setw(12) << p.name << p.library << " (" << extensions
              << ")\n";
  }
  if (r.handleSelectors.all().empty() && r.weightSolvers.all().empty() && r.deformers.all().empty()) {
    std::cout << "no plugins found; searched:\n";
    for (const auto& dir : PluginManager::defaultSearchPath()) std::cout << "  " << dir.string() << '\n';
  }
  if (!plugins.failures().empty()) {
    std::cout << "refused:\n";
    for (const auto& f : plugins.failures()) std::cout << "  " << f.file << ": " << f.reason << '\n';
  }
  return 0;
}

Command pluginsCommand() {
  return {"plugins", "skinning plugins", "list the loaded plugins (kind, name, library) and the refused libraries", {},
          {},        runPlugins};
}

}  // namespace skinning::cli
