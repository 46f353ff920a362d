// The library's only exported symbol: the versioned entry point registering `lbs`.
#include "linear_blend_skinning.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::LinearBlendSkinning::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
