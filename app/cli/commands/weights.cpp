// skinning weights: see the usage below.
#include <iostream>

#include "../common.h"
#include "skinning/io/dmat.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

int cmdWeights(const Arguments& args, PluginManager& plugins) {
  const std::string out = args.required("out");
  checkOutputOptions(args);
  const auto bench = workbenchArgument(args, plugins);
  const auto sessionPointer = weightedSession(*bench, args, setupArgument(*bench, args, "param"));
  const Session& session = *sessionPointer;
  if (args.has("binary"))
    io::writeDmatBinary(out, session.weights());  // libigl's binary layout: 8 bytes a value, read back bit-exact
  else
    io::writeDmat(out, session.weights());
  std::cout << "wrote " << session.weights().rows() << " x " << session.weights().cols()
            << (args.has("binary") ? " weights (binary) to " : " weights to ") << out << '\n';
  return 0;
}

}  // namespace

Command weightsCommand() {
  return {
      "weights",
      "skinning weights DIR|MODEL [--handles NAME] [--handles-param k=v] [--solver NAME] [--param k=v ...] --out "
      "W.dmat "
      "[--binary]",
      "solve skinning weights and write them (#V x K .dmat; --binary: libigl's binary .dmat, read by --weights too)",
      {"handles", "handles-param", "solver", "param", "out", "animation"},
      {"binary"},
      cmdWeights};
}

}  // namespace skinning::cli
