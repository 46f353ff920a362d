// The library's only exported symbol: the versioned entry point registering `ddm`.
#include "direct_delta_mush.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::DirectDeltaMush::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
