// skinning export: the character and its animation for other tools (glTF).
#include <iostream>

#include "../common.h"
#include "skinning/error.h"
#include "skinning/frame_export.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

// Frame times of an export: --frames N evenly over the duration; by default the
// animation's own keys (the course's reference frames, a clip's key times), so a
// viewer interpolating between them plays exactly the framework's animation.
std::vector<double> frameTimes(const Arguments& args, const Animation& animation, double duration) {
  std::vector<double> times;
  if (!args.has("frames")) {
    if (const PoseClip* clip = animation.clip()) {
      const double scale = clip->duration() > 0 ? duration / clip->duration() : 0.0;
      for (double t : clip->keyTimes()) times.push_back(t * scale);
    } else {
      const int L = animation.frameCount();
      for (int l = 0; l < L; ++l) times.push_back(L == 1 ? 0.0 : duration * l / (L - 1));
    }
    if (times.size() >= 2) return times;
    times.clear();
  }
  const long long frames = frameCount(args, 2, 2);
  for (long long i = 0; i < frames; ++i)
    times.push_back(duration * static_cast<double>(i) / static_cast<double>(frames - 1));
  return times;
}

int cmdExport(const Arguments& args, PluginManager& plugins) {
  const fs::path out = args.required("out");
  checkOutputOptions(args);
  const CharacterWriterInfo& writerInfo = writerFor(plugins.registry(), out);
  const auto bench = workbenchArgument(args, plugins);
  const MethodSet setup = setupArgument(*bench, args, "solver-param");
  const bool rig = plugins.registry().deformers.get(setup.deformer.name, "deformer").capabilities.exportsAsSkinnedRig;
  const std::string as = args.value("as", rig ? "skinned" : "morph");
  if (as != "skinned" && as != "morph") throw Error("--as " + as + ": expected skinned or morph");
  if (as == "skinned" && !rig)
    throw Error("--as skinned writes a rig that viewers play with LBS; use --as morph to bake '" + setup.deformer.name +
                "'");
  const Character& c = bench->character();
  const double duration = animationDuration(args, animationOf(c));
  const auto sessionPointer = weightedSession(*bench, args, setup);
  Session& session = *sessionPointer;
  std::vector<double> times = frameTimes(args, *c.animation, duration);
  std::vector<PoseParameters> poses;
  for (double t : times) poses.push_back(c.animation->sample(t, duration));
  bindDeformer(session, setup.deformer);
  const CharacterExport what =
      animationExport(session, std::move(times), std::move(poses), as == "skinned", !args.has("frames"));
  writeCharacterFile(plugins.registry(), out, what);
  std::cout << "wrote " << out.string() << ": ";
  if (what.clips.empty())
    std::cout << what.times.size() << " frames";
  else
    std::cout << what.clips.size() << (what.clips.size() == 1 ? " clip" : " clips")
              << " with the file's keys and interpolation";
  std::cout << " over " << formatTime(duration) << " s as "
            << (as == "skinned" ? "a skinned rig (mesh, skeleton, weights, joint animation)"
                                : "morph targets baked from '" + setup.deformer.name + "'")
            << " with " << writerInfo.name << '\n';
  return 0;
}

}  // namespace

Command exportCommand() {
  return {"export",
          "skinning export DIR|MODEL [--animation N|NAME|all] [--handles NAME] [--solver NAME | --weights W.dmat]\n"
          "                [--deformer NAME] [--param k=v ...] --out anim.glb [--as skinned|morph] [--frames N]\n"
          "                [--duration D | --rate R]\n"
          "  frames: the animation's own keys (a file's clips keep its keys and interpolation), or --frames N evenly\n"
          "  --as skinned (default for lbs): mesh, skeleton, weights and joint animation, played by any glTF viewer;\n"
          "  --as morph (default for other deformers): every frame baked as a morph target keyed in time",
          "write the character and its animation for other tools (glTF)",
          concat(kWeightOptions, {"deformer", "param", "out", "as", "frames", "duration", "rate"}),
          {},
          cmdExport};
}

}  // namespace skinning::cli
