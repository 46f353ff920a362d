#pragma once
// The registry of method plugins, and the entry point every plugin library exports.
//
// A plugin library defines a function `void registerPlugins(skinning::Registry&)`
// that adds one PluginInfo per method, and exports it with
//     SKINNING_PLUGIN(registerPlugins)
// The loader (plugin_manager.h) checks the library's API version before calling it.
// Tests may call the same function on a Registry of their own.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "skinning/plugin/interfaces.h"
#include "skinning/plugin/parameters.h"

// Bump whenever this file or any header it reaches (the #include "skinning/..." closure:
// interfaces.h, parameters.h, error.h, character.h, animation.h, mesh.h, skeleton.h,
// rotation.h) changes other than in comments or formatting, then record the new version's
// fingerprint in core/abi/plugin_api.txt with `python3 tools/abi_fingerprint.py --update`.
// ctest abi.plugin_api fails until both are done (docs/architecture.md, "Plugin API version").
#define SKINNING_PLUGIN_API_VERSION 10

namespace skinning {

// What a method needs and offers, declared by the plugin, so hosts ask the
// method instead of comparing its name (version 7 added the last two).
struct Capabilities {
  bool needsExamples = false;  // Deformer: needs BindInput::examples; WeightSolver: fits Character::examples
  // The output is a least-squares fit (e.g. Poisson stitching): exact
  // contracts (rest pose, examples) hold only up to the fit's residual.
  bool leastSquaresFit = false;
  // WeightSolver: returns the weights the character came with (Character::weights
  // or a file) and ignores the handles, so their contract is not checked and hosts
  // need not select handles for it.
  bool usesCharacterWeights = false;
  // Deformer: its frames are the linear blend of the bone transforms by the
  // weights, which is what glTF/FBX viewers compute from a skinned rig, so an
  // export can write the rig itself instead of baked frames.
  bool exportsAsSkinnedRig = false;
  // Deformer: the statistics (by name) that each deform() updates, e.g. a
  // per-frame fit residual; hosts report or record them per frame. The others
  // are fixed at bind.
  std::vector<std::string> frameStatistics;
};

template <class Interface>
struct PluginInfo {
  std::string name;         // unique per kind, e.g. "lbs"
  std::string description;  // one line
  std::vector<ParameterSpec> parameters;
  Capabilities capabilities;
  std::function<std::unique_ptr<Interface>(const ParameterSet&)> create;
  std::vector<std::string> fileExtensions;  // character readers/writers: lower case with the dot, e.g. ".glb"
  std::string library;                      // filled in by the registry: the file it came from

  ParameterSet defaults() const { return ParameterSet(parameters); }
};

using HandleSelectorInfo = PluginInfo<HandleSelector>;
using WeightSolverInfo = PluginInfo<WeightSolver>;
using DeformerInfo = PluginInfo<Deformer>;
using CharacterReaderInfo = PluginInfo<CharacterReader>;
using CharacterWriterInfo = PluginInfo<CharacterWriter>;

template <class Interface>
class PluginList {
 public:
  const std::vector<PluginInfo<Interface>>& all() const { return plugins_; }
  // nullptr if absent.
  const PluginInfo<Interface>* find(const std::string& name) const {
    for (const auto& p : plugins_)
      if (p.name == name) return &p;
    return nullptr;
  }
  // Throws Error naming the known plugins if absent.
  const PluginInfo<Interface>& get(const std::string& name, const char* kind) const {
    if (const auto* p = find(name)) return *p;
    std::string known;
    for (const auto& p : plugins_) known += (known.empty() ? "" : ", ") + p.name;
    throw Error(std::string("no ") + kind + " plugin named '" + name +
                "' (loaded: " + (known.empty() ? "none" : known) + ")");
  }
  // The plugin's parameters set from "key=value" strings; throws Error for an
  // unknown plugin, an unknown key or a bad value (hosts check a whole command
  // line this way before any work starts).
  ParameterSet parameters(const std::string& name, const std::vector<std::string>& assignments,
                          const char* kind) const {
    ParameterSet params = get(name, kind).defaults();
    for (const auto& a : assignments) params.assign(a);
    return params;
  }
  // Creates an instance with parameters given as "key=value" strings.
  std::unique_ptr<Interface> create(const std::string& name, const std::vector<std::string>& assignments,
                                    const char* kind) const {
    return get(name, kind).create(parameters(name, assignments, kind));
  }
  void add(PluginInfo<Interface> info, const std::string& library, const char* kind) {
    if (find(info.name)) throw Error(std::string("duplicate ") + kind + " plugin '" + info.name + "'");
    if (!info.create) throw Error(std::string(kind) + " plugin '" + info.name + "' has no factory");
    info.library = library;
    plugins_.push_back(std::move(info));
  }
  void clear() { plugins_.clear(); }

 private:
  std::vector<PluginInfo<Interface>> plugins_;
};

class Registry {
 public:
  void add(HandleSelectorInfo info) { handleSelectors.add(std::move(info), currentLibrary, "handle selector"); }
  void add(WeightSolverInfo info) { weightSolvers.add(std::move(info), currentLibrary, "weight solver"); }
  void add(DeformerInfo info) { deformers.add(std::move(info), currentLibrary, "deformer"); }
  void add(CharacterReaderInfo info) { characterReaders.add(std::move(info), currentLibrary, "character reader"); }
  void add(CharacterWriterInfo info) { characterWriters.add(std::move(info), currentLibrary, "character writer"); }

  PluginList<HandleSelector> handleSelectors;
  PluginList<WeightSolver> weightSolvers;
  PluginList<Deformer> deformers;
  PluginList<CharacterReader> characterReaders;
  PluginList<CharacterWriter> characterWriters;
  std::string currentLibrary;  // set by the loader while a library registers
};

// Layout of the exported entry; apiVersion stays the first member forever.
struct PluginEntry {
  int apiVersion;
  void (*registerPlugins)(Registry&);
};

}  // namespace skinning

#define SKINNING_PLUGIN_ENTRY_SYMBOL "skinning_plugin_entry"

#define SKINNING_PLUGIN(registerFunction)                                                                  \
  extern "C" __attribute__((visibility("default"))) const skinning::PluginEntry* skinning_plugin_entry() { \
    static const skinning::PluginEntry entry{SKINNING_PLUGIN_API_VERSION, &registerFunction};              \
    return &entry;                                                                                         \
  }
