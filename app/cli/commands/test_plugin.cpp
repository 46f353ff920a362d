// skinning test-plugin: see the usage below.
#include <unistd.h>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "../common.h"
#include "skinning/error.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

// Runs the conformance suite (skinning-conformance, installed beside this
// program) on the given plugin files only: every contract of their interfaces,
// at the defaults and at every declared parameter corner. Weights for deformer
// tests come from the harmonic plugin on the default search path. gtest options
// (--gtest_filter=...) after `--` are passed on.
int cmdTestPlugin(const Arguments& args, PluginManager&) {
  if (args.positional().empty()) throw Error("name one or more plugin files (skinning_plugin_NAME.so)");
  std::string files;
  for (const auto& f : args.positional()) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) throw FileError(f, 0, "no such plugin file");
    files.append(files.empty() ? "" : ":").append(fs::absolute(f).string());
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path runner = exe.parent_path() / "skinning-conformance";
  if (ec || !fs::exists(runner))
    throw Error("skinning-conformance was not found beside " + exe.string() + " (build it or install the SDK)");
  ::setenv("SKINNING_CONFORMANCE_PLUGIN_FILES", files.c_str(), 1);
  std::vector<std::string> argvStrings = {runner.string()};
  for (const auto& option : args.all("gtest")) argvStrings.push_back("--gtest_" + option);
  std::vector<char*> argvPointers;
  for (auto& a : argvStrings) argvPointers.push_back(a.data());
  argvPointers.push_back(nullptr);
  std::cout.flush();
  ::execv(runner.c_str(), argvPointers.data());
  throw Error("cannot run " + runner.string() + ": " + std::strerror(errno));
}

}  // namespace

Command testPluginCommand() {
  return {"test-plugin",
          "skinning test-plugin PLUGIN.so... [--gtest filter=PATTERN ...]\n"
          "  --gtest k=v is passed to the gtest runner as --gtest_k=v (e.g. --gtest filter=*Deformer*)",
          "run the conformance suite on plugin files (every interface contract, defaults and parameter corners)",
          {"gtest"},
          {},
          cmdTestPlugin};
}

}  // namespace skinning::cli
