#include "harmonic_weight_solver.h"

namespace {
void registerPlugins(skinning::Registry& registry) { registry.add(skinning::plugins::HarmonicWeightSolver::info()); }
}  // namespace

SKINNING_PLUGIN(registerPlugins)
