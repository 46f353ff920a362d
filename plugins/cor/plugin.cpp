// The library's only exported symbol: the versioned entry point registering `cor`.
#include "optimized_centers.h"

namespace {
void registerPlugins(skinning::Registry& registry) {
  registry.add(skinning::plugins::OptimizedCentersOfRotation::info());
}
}  // namespace

SKINNING_PLUGIN(registerPlugins)
