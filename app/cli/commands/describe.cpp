// skinning describe: see the usage below.
#include <algorithm>
#include <cmath>
#include <iostream>

#include "../common.h"
#include "skinning/error.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

int cmdDescribe(const Arguments& args, PluginManager& plugins) {
  const Registry& r = plugins.registry();
  for (const auto& name : args.positional())
    if (!r.handleSelectors.find(name) && !r.weightSolvers.find(name) && !r.deformers.find(name)) {
      std::string known;
      for (const auto& p : r.handleSelectors.all()) known += " " + p.name;
      for (const auto& p : r.weightSolvers.all()) known += " " + p.name;
      for (const auto& p : r.deformers.all()) known += " " + p.name;
      throw Error("no plugin named '" + name + "' (loaded:" + (known.empty() ? " none" : known) + ")");
    }
  auto describe = [&](const auto& all, const char* kind) {
    for (const auto& p : all) {
      if (!args.positional().empty() &&
          std::find(args.positional().begin(), args.positional().end(), p.name) == args.positional().end())
        continue;
      std::cout << kind << " " << p.name << ": " << p.description << '\n';
      if (p.capabilities.needsExamples)
        std::cout << (std::string(kind) == "weight-solver"
                          ? "  fitted to example shapes (or frames of the character's own skin); reads no handles\n"
                          : "  needs example poses\n");
      for (const auto& s : p.parameters) {
        std::cout << "  --param " << s.name << "=<" << toString(s.type) << "> (default "
                  << ParameterSet(p.parameters).toText(s.name) << ")";
        if (s.type == ParameterType::Choice) {
          std::cout << " one of:";
          for (const auto& c : s.choices) std::cout << ' ' << c;
        } else if ((s.type == ParameterType::Number || s.type == ParameterType::Integer) && std::isfinite(s.minimum) &&
                   std::isfinite(s.maximum)) {
          std::cout << " in [" << s.minimum << ", " << s.maximum << "]";
        }
        std::cout << "\n      " << s.help << '\n';
      }
    }
  };
  describe(r.handleSelectors.all(), "handle-selector");
  describe(r.weightSolvers.all(), "weight-solver");
  describe(r.deformers.all(), "deformer");
  return 0;
}

}  // namespace

Command describeCommand() {
  return {"describe", "skinning describe [NAME...]", "describe plugins and their parameters", {}, {}, cmdDescribe};
}

}  // namespace skinning::cli
