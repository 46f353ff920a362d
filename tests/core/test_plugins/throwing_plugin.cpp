// Test plugin `skinning_plugin_test_throwing.so`: registers one method, then
// throws a skinning::Error from its registration function. The loader must
// record the failure, keep nothing of the library, and survive unloading it
// while the exception (whose type information may live in the library) is handled.
#include "skinning/plugin/registry.h"

namespace {

using namespace skinning;

class NoHandles : public HandleSelector {
 public:
  Eigen::VectorXi select(const Character& c) override { return Eigen::VectorXi::Constant(c.mesh.vertexCount(), -1); }
};

// Defined here, so its vtable and type information live in this library.
class PluginSpecificError : public Error {
 public:
  using Error::Error;
};

void registerPlugins(Registry& registry) {
  HandleSelectorInfo info;
  info.name = "test_throwing_selector";
  info.description = "Test: registered before the failure";
  info.create = [](const ParameterSet&) { return std::make_unique<NoHandles>(); };
  registry.add(std::move(info));
  throw PluginSpecificError("deliberate failure while registering");
}

}  // namespace

SKINNING_PLUGIN(registerPlugins)
