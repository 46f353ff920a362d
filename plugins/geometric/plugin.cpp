#include "geometric_handle_selector.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::GeometricHandleSelector::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
