// The plugin's entry point: what `skinning plugins` and the viewer see.
#include "smoothed_lbs.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(example::SmoothedLbs::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
