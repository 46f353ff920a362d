// The library's only exported symbol: the versioned entry point registering the `assimp` character reader.
#include "assimp_reader.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::AssimpReader::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
