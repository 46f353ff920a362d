// `skinning`: the command-line host. Every subcommand loads the plugins found at
// run time (see core/include/skinning/plugin/plugin_manager.h) and sets its
// methods up through a skinning::Workbench; `skinning COMMAND --help` describes
// each one. The commands live in commands/<name>.cpp.
#include <algorithm>
#include <csignal>
#include <iomanip>
#include <iostream>

#include "common.h"
#include "skinning/error.h"
#include "skinning/parallel.h"

using namespace skinning;
using namespace skinning::cli;

namespace skinning::cli {
Command pluginsCommand();
Command describeCommand();
Command infoCommand();
Command skeletonCommand();
Command handlesCommand();
Command weightsCommand();
Command deformCommand();
Command unposeCommand();
Command exportCommand();
Command convertCommand();
Command evaluateCommand();
Command testPluginCommand();
Command demoCommand();
}  // namespace skinning::cli

namespace {

std::vector<Command> commands() {
  return {pluginsCommand(),  describeCommand(),   infoCommand(),   skeletonCommand(), handlesCommand(),
          weightsCommand(),  deformCommand(),     unposeCommand(), exportCommand(),   convertCommand(),
          evaluateCommand(), testPluginCommand(), demoCommand()};
}

void printUsage() {
  std::cout << "skinning: skeletal deformation of triangle meshes\n\nusage:\n";
  for (const auto& c : commands()) std::cout << "  " << std::left << std::setw(12) << c.name << c.summary << '\n';
  std::cout << "\n'skinning COMMAND --help' shows a command's options; every command takes --threads N (default: "
               "every core). Plugins are searched in "
               "$SKINNING_PLUGIN_PATH, next to the executable and in the build tree.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    printUsage();
    return argc < 2 ? 1 : 0;
  }
  const std::string name = argv[1];
  const auto all = commands();
  auto it = std::find_if(all.begin(), all.end(), [&](const Command& c) { return c.name == name; });
  if (it == all.end()) {
    std::cerr << "skinning: unknown command '" << name << "'\n";
    printUsage();
    return 2;
  }
  // Exceeding a file-size limit (ulimit -f) is a failed write, not a killed process.
  std::signal(SIGXFSZ, SIG_IGN);
  // The plugins outlive everything they made, including the exception being
  // reported below (its code may live in a plugin library).
  PluginManager plugins;
  try {
    // --threads N is every command's: the per-frame kernels and the binds use
    // up to N threads (0 or absent: every core); results do not depend on N.
    std::vector<std::string> valueOptions = it->valueOptions;
    valueOptions.push_back("threads");
    Arguments args(argc, argv, 2, valueOptions, it->flags);
    if (args.helpRequested()) {
      std::cout << "usage: " << it->usage << " [--threads N]\n\n" << it->summary << '\n';
      return 0;
    }
    if (args.has("threads")) setThreadCount(static_cast<int>(args.integer("threads", 0, 0, 1024)));
    plugins.loadDefaultPaths();
    return it->run(args, plugins);
  } catch (...) {
    std::cout.flush();
    std::cerr << "skinning " << name << ": error: " << currentExceptionMessage() << '\n';
    return 1;
  }
}
