// skinning info: see the usage below.
#include <iomanip>
#include <iostream>

#include "../common.h"
#include "skinning/error.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

int cmdInfo(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = datasetArgument(args);
  const Character c = characterArgument(args, plugins);
  const Components components = connectedComponents(c.mesh);
  const int K = c.skeleton.boneCount();
  std::cout << "dataset:              " << dir.string() << '\n'
            << "vertices:             " << c.mesh.vertexCount() << '\n'
            << "faces:                " << c.mesh.faceCount() << '\n'
            << "connected components: " << components.count << '\n'
            << "bones:                " << K << '\n'
            << "roots:                " << c.skeleton.roots().size() << " (";
  for (std::size_t i = 0; i < c.skeleton.roots().size(); ++i) std::cout << (i ? " " : "") << c.skeleton.roots()[i];
  std::cout << ")\n"
            << "reference frames:     " << (c.animation ? c.animation->frameCount() : 0) << '\n'
            << "example poses:        " << c.examples.size() << '\n'
            << "weights:              "
            << (c.weights ? "present (" + std::to_string(c.weights->cols()) + " bones; --solver file uses them)"
                          : std::string("none of its own"))
            << '\n';
  if (!c.parts.empty()) {
    std::cout << "parts of the file:    " << c.parts.size() << '\n';
    for (const ImportedPart& part : c.parts) std::cout << "  " << part.part << ": " << part.outcome << '\n';
  }
  if (!c.clips.empty()) {
    std::cout << "animation clips:      " << c.clips.size() << '\n';
    for (std::size_t i = 0; i < c.clips.size(); ++i)
      std::cout << "  " << i << ": '" << c.clips[i].name << "' " << formatTime(c.clips[i].clip->duration()) << " s, "
                << c.clips[i].clip->keyTimes().size() << " keys\n";
    std::cout << "playing:              " << animationDescription(c) << '\n';
  }
  if (!c.boneNames.empty()) {
    std::cout << "bone names:          ";
    for (int k = 0; k < K; ++k) std::cout << ' ' << k << ':' << c.boneNames[static_cast<std::size_t>(k)];
    std::cout << '\n';
  }
  std::error_code ec;
  if (!fs::is_regular_file(c.handlesPath(), ec)) {
    std::cout << "handles:              none (no handles.dmat)\n";
    return 0;
  }
  const Eigen::VectorXi H = loadHandles(c.handlesPath(), c.mesh.vertexCount(), K);
  const std::vector<int> counts = handleCounts(H, K);
  std::cout << "handle vertices per bone (handles.dmat):\n";
  for (int k = 0; k < K; ++k) std::cout << "  bone " << std::setw(3) << k << ": " << counts[k] << '\n';
  std::vector<int> empty;
  for (int k = 0; k < K; ++k)
    if (counts[k] == 0) empty.push_back(k);
  std::cout << "bones without handle vertices: " << empty.size();
  for (int k : empty) std::cout << ' ' << k;
  std::vector<int> componentHasHandle(components.count, 0), componentSize(components.count, 0);
  for (Eigen::Index v = 0; v < H.size(); ++v) {
    ++componentSize[components.label(v)];
    if (H(v) >= 0) componentHasHandle[components.label(v)] = 1;
  }
  int loose = 0, looseVertices = 0;
  for (int i = 0; i < components.count; ++i)
    if (!componentHasHandle[i]) {
      ++loose;
      looseVertices += componentSize[i];
    }
  std::cout << "\ncomponents without handle vertices: " << loose << " (" << looseVertices << " vertices)\n";
  return 0;
}

}  // namespace

Command infoCommand() {
  return {"info",
          "skinning info DIR|MODEL [--animation N|NAME|all]",
          "counts of a character: vertices, faces, components, bones, roots, frames, clips, weights, the parts of an "
          "imported file and what became of each, handles per bone",
          {"animation"},
          {},
          cmdInfo};
}

}  // namespace skinning::cli
