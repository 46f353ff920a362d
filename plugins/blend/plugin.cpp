// The library's only exported symbol: the versioned entry point registering `blend`.
#include "weight_blended_skinning.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::WeightBlendedSkinning::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
