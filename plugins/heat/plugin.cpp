// The library's only exported symbol: the versioned entry point registering `heat`.
#include "heat_weight_solver.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::HeatWeightSolver::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
