// The library's only exported symbol: the versioned entry point registering `perface`.
#include "per_face_skinning.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::PerFaceSkinning::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
