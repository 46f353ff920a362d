// The library's only exported symbol: the versioned entry point registering `deltamush`.
#include "delta_mush.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::DeltaMush::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
