// Test plugin `skinning_plugin_test_mismatch.so`: its entry point reports
// SKINNING_PLUGIN_API_VERSION + 1, as a library built against a newer (or older)
// framework would. The loader must refuse it without calling registerPlugins.
#include <cstdlib>

#include "skinning/plugin/registry.h"

namespace {

void registerPlugins(skinning::Registry&) {
  // Reaching this means the version check failed to protect the host.
  std::abort();
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const skinning::PluginEntry* skinning_plugin_entry() {
  static const skinning::PluginEntry entry{SKINNING_PLUGIN_API_VERSION + 1, &registerPlugins};
  return &entry;
}
