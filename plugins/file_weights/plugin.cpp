#include "file_weight_solver.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::FileWeightSolver::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
