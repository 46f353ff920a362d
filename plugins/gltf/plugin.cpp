// The library's only exported symbol: the versioned entry point registering the `gltf` character reader and writer.
#include "gltf_reader.h"
#include "gltf_writer.h"

namespace {
void registerPlugins(skinning::Registry& registry) {
  registry.add(skinning::plugins::GltfReader::info());
  registry.add(skinning::plugins::GltfWriter::info());
}
}  // namespace

SKINNING_PLUGIN(registerPlugins)
