// The library's only exported symbol: the versioned entry point registering `context`.
#include "context_aware_deformer.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::ContextAwareDeformer::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
