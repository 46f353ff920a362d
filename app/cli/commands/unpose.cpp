// skinning unpose: the example shapes of a deformer that learns from them, unposed.
#include <cmath>
#include <iostream>

#include "../common.h"
#include "skinning/error.h"
#include "skinning/io/obj.h"
#include "skinning/io/output_file.h"
#include "skinning/mesh.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

// The deformer unpose uses unless --deformer names another: the one that
// learns from example shapes (context-aware deformation).
constexpr const char* kUnposingDeformer = "context";

int cmdUnpose(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = args.required("out-dir");
  checkOutputOptions(args);
  const auto bench = workbenchArgument(args, plugins);
  const MethodSet setup = setupArgument(*bench, args, "solver-param", kUnposingDeformer);
  const auto sessionPointer = weightedSession(*bench, args, setup);
  Session& session = *sessionPointer;
  bindDeformer(session, setup.deformer);
  const auto unposed = session.unposedExamples();
  if (unposed.empty()) throw Error("deformer '" + setup.deformer.name + "' does not unpose examples");
  const Character& c = session.character();
  io::OutputFolder folder(dir, "eg", "_unposed.obj");  // example names are eg*
  for (std::size_t j = 0; j < unposed.size(); ++j)
    folder.write(c.examples[j].name + "_unposed.obj",
                 [&](std::ostream& out) { io::writeObj(out, unposed[j], c.mesh.F); });
  folder.commit();
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  for (std::size_t j = 0; j < unposed.size(); ++j) {
    const double rms = std::sqrt((unposed[j] - c.mesh.V).rowwise().squaredNorm().mean());
    std::cout << "wrote " << (dir / (c.examples[j].name + "_unposed.obj")).string()
              << " (RMS distance to the rest shape " << rms << ", " << 100 * rms / diagonal
              << "% of the bounding-box diagonal)\n";
  }
  return 0;
}

}  // namespace

Command unposeCommand() {
  return {"unpose",
          "skinning unpose DIR [--handles NAME] [--solver NAME | --weights W.dmat] [--deformer context] [--param "
          "mode=...] --out-dir DIR",
          "write the unposed example shapes of a deformer that learns from examples",
          concat(kWeightOptions, {"deformer", "param", "out-dir"}),
          {},
          cmdUnpose};
}

}  // namespace skinning::cli
