// skinning handles: see the usage below.
#include <iomanip>
#include <iostream>

#include "../common.h"
#include "skinning/handle_comparison.h"
#include "skinning/io/dmat.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

int cmdHandles(const Arguments& args, PluginManager& plugins) {
  checkOutputOptions(args);
  const auto bench = workbenchArgument(args, plugins);
  const std::string name = args.value("handles", defaultHandleSelector(bench->character()));
  auto sessionPointer = bench->session();
  Session& session = *sessionPointer;
  session.selectHandles({name, args.all("param")});
  const int K = session.character().skeleton.boneCount();
  const std::vector<int> counts = handleCounts(session.handles(), K);
  std::cout << "handle selector " << name << ": " << (session.handles().array() >= 0).count() << " of "
            << session.handles().size() << " vertices in " << std::fixed << std::setprecision(2)
            << session.handlesMilliseconds() << " ms\n"
            << std::defaultfloat << std::setprecision(6);
  printStatistics(session.handlesResult().statistics);
  if (auto other = args.value("compare-to")) {
    const HandlesResult reference = bench->handles({*other, {}});
    std::cout << "compared with " << *other << ":\n"
              << formatHandleComparison(compareHandles(session.handles(), *reference.value, K));
  } else {
    for (int k = 0; k < K; ++k) std::cout << "  bone " << std::setw(3) << k << ": " << counts[k] << '\n';
  }
  int empty = 0;
  for (int k = 0; k < K; ++k) empty += counts[k] == 0;
  if (empty) {
    std::cout << "bones without handle vertices:";
    for (int k = 0; k < K; ++k)
      if (counts[k] == 0) std::cout << ' ' << k;
    std::cout << '\n';
  }
  if (auto out = args.value("out")) {
    io::writeDmat(*out, Eigen::MatrixXi(session.handles()));
    std::cout << "wrote " << *out << '\n';
  }
  return 0;
}

}  // namespace

Command handlesCommand() {
  return {"handles",
          "skinning handles DIR|MODEL [--handles NAME] [--param k=v ...] [--compare-to NAME] [--out H.dmat]",
          "select handle vertices; per-bone counts or a comparison table (IoU, coverage)",
          {"handles", "param", "compare-to", "out", "animation"},
          {},
          cmdHandles};
}

}  // namespace skinning::cli
