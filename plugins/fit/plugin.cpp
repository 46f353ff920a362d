#include "fitted_weight_solver.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::FittedWeightSolver::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
