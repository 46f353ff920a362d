#include "cylinder_handle_selector.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::CylinderHandleSelector::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
