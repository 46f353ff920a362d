// The library's only exported symbol: the versioned entry point registering `dqs`.
#include "dual_quaternion_skinning.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::DualQuaternionSkinning::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
