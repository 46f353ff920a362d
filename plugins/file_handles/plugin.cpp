#include "file_handle_selector.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::FileHandleSelector::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
