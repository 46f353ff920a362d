// Test plugin `skinning_plugin_test_good_twin.so`: well-formed, but provides a
// handle selector named like one of skinning_plugin_test_good.so's, so it must be
// refused as a duplicate (and its other method must not be registered either).
#include "skinning/plugin/registry.h"

namespace {

using namespace skinning;

class NoHandles : public HandleSelector {
 public:
  Eigen::VectorXi select(const Character& c) override { return Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1); }
};

void registerPlugins(Registry& registry) {
  HandleSelectorInfo unique;
  unique.name = "test_twin_only";
  unique.description = "Test: would be new";
  unique.create = [](const ParameterSet&) { return std::make_unique<NoHandles>(); };
  registry.add(std::move(unique));

  HandleSelectorInfo clash;
  clash.name = "test_constant";
  clash.description = "Test: clashes with skinning_plugin_test_good";
  clash.create = [](const ParameterSet&) { return std::make_unique<NoHandles>(); };
  registry.add(std::move(clash));
}

}  // namespace

SKINNING_PLUGIN(registerPlugins)
