#include "biharmonic_weight_solver.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::BiharmonicWeightSolver::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
