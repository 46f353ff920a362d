#include "bounded_biharmonic_weights.h"

namespace {
void registerPlugins(skinning::Registry& registry) {
  registry.add(skinning::plugins::BoundedBiharmonicWeights::info());
}
}  // namespace

SKINNING_PLUGIN(registerPlugins)
