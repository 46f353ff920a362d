#include "skinning/frame_export.h"

#include <chrono>
#include <cstdio>

#include "skinning/error.h"
#include "skinning/io/obj.h"
#include "skinning/io/output_file.h"

namespace skinning {

int writeFrameFolder(const std::filesystem::path& dir, const std::string& prefix, long long count,
                     const std::function<void(long long, std::ostream&)>& write) {
  io::OutputFolder folder(dir, prefix, ".obj");
  for (long long i = 0; i < count; ++i) {
    char number[32];
    std::snprintf(number, sizeof number, "%04lld", i);
    folder.write(prefix + number + ".obj", [&](std::ostream& out) { write(i, out); });
  }
  return folder.commit();
}

double writeObjFrames(Session& session, const std::filesystem::path& dir, const std::vector<PoseParameters>& poses,
                      int* removed) {
  const Character& c = session.character();
  Eigen::MatrixXd V;
  double total = 0;
  const int stale =
      writeFrameFolder(dir, "frame_", static_cast<long long>(poses.size()), [&](long long i, std::ostream& out) {
        const auto start = std::chrono::steady_clock::now();
        session.deform(poses[static_cast<std::size_t>(i)], V);
        total += millisecondsSince(start);
        io::writeObj(out, V, c.mesh.F);
      });
  if (removed) *removed = stale;
  return poses.empty() ? 0.0 : total / static_cast<double>(poses.size());
}

namespace {
// The node animations `clip` plays one after another (itself, or the parts of a
// sequence), when all are of one hierarchy and skin; empty otherwise.
std::vector<std::shared_ptr<const NodeAnimation>> nodeClipsOf(const std::shared_ptr<const PoseClip>& clip) {
  std::vector<std::shared_ptr<const PoseClip>> parts{clip};
  if (const auto* sequence = dynamic_cast<const ClipSequence*>(clip.get())) parts = sequence->parts();
  std::vector<std::shared_ptr<const NodeAnimation>> clips;
  for (const auto& part : parts) {
    auto node = std::dynamic_pointer_cast<const NodeAnimation>(part);
    if (!node) return {};
    if (!clips.empty() &&
        (node->jointNodes() != clips.front()->jointNodes() || node->nodes().parent != clips.front()->nodes().parent))
      return {};
    clips.push_back(std::move(node));
  }
  return clips;
}
}  // namespace

CharacterExport animationExport(Session& session, std::vector<double> times, std::vector<PoseParameters> poses,
                                bool skinned, bool keepClips) {
  if (times.size() != poses.size())
    throw Error("export: " + std::to_string(times.size()) + " frame times for " + std::to_string(poses.size()) +
                " poses");
  const DeformerInfo* info = session.deformerInfo();
  if (!info) throw Error("export: no deformer bound");
  if (skinned && !info->capabilities.exportsAsSkinnedRig)
    throw Error(
        "deformer '" + info->name +
        "' does not export as a skinned rig (viewers would play it with LBS); bake its frames as morph targets");
  CharacterExport what{
      session.character(), session.weights(), std::move(times), std::move(poses), {}, session.deformerName(), {}, 1.0};
  const auto& animation = session.character().animation;
  if (skinned && keepClips && animation && animation->clip() && !what.times.empty()) {
    what.clips = nodeClipsOf(animation->sharedClip());
    const double d = animation->clip()->duration();
    what.timeScale = d > 0 ? what.times.back() / d : 1.0;
  }
  if (!skinned) {
    Eigen::MatrixXd V;
    for (const auto& pose : what.poses) {
      session.deform(pose, V);
      what.frames.push_back(V);
    }
  }
  return what;
}

void writeCharacterFile(const Registry& registry, const std::filesystem::path& file, const CharacterExport& what) {
  const CharacterWriterInfo& info = writerFor(registry, file);
  auto writer = info.create(info.defaults());
  writer->write(file, what);
}

}  // namespace skinning
