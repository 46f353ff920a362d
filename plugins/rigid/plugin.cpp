// The library's only exported symbol: SKINNING_PLUGIN defines the versioned entry
// point that the loader calls to register this library's methods.
#include "rigid_skinning.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::RigidSkinning::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
