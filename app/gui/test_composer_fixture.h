#pragma once
// What the frame composer's tests share (test_frame_composer*.cpp): LBS and DQS
// bound on one character, as the window's combo boxes name them (every step
// resolved by the workbench).
#include <filesystem>
#include <memory>
#include <string>

#include "skinning/plugin/plugin_manager.h"
#include "skinning/workbench.h"

struct LbsDqsFixture {
  skinning::PluginManager plugins;  // first: destroyed after everything its plugins made
  std::shared_ptr<skinning::Workbench> bench;
  std::unique_ptr<skinning::Session> lbs, dqs;
  skinning::MethodSet lbsSetup, dqsSetup;
};

// The character in folder `dir` with the default plugins (and those in
// `extraPlugins`, if given); null when the folder or the lbs, dqs or `required`
// deformer is missing.
inline std::unique_ptr<LbsDqsFixture> makeLbsDqsFixture(const std::string& dir, const char* extraPlugins = nullptr,
                                                        const char* required = nullptr) {
  using namespace skinning;
  if (!std::filesystem::is_directory(dir)) return nullptr;
  auto f = std::make_unique<LbsDqsFixture>();
  f->plugins.loadDefaultPaths();
  if (extraPlugins) f->plugins.loadDirectory(extraPlugins);
  const Registry& r = f->plugins.registry();
  if (!r.deformers.find("lbs") || !r.deformers.find("dqs") || (required && !r.deformers.find(required))) return nullptr;
  f->bench = Workbench::create(r, std::make_shared<const Character>(loadCharacter(r, dir)));
  f->lbsSetup = f->bench->resolve({{}, {}, {"lbs", {}}});
  f->dqsSetup = f->bench->resolve({{}, {}, {"dqs", {}}});
  f->lbs = f->bench->session(f->lbsSetup);
  f->dqs = f->bench->session(f->dqsSetup);
  return f;
}
