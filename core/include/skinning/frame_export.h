#pragma once
// What every host writes when it exports a bound session's animation: OBJ
// frames into a folder, and a character file (glTF, ...) through the writer
// plugin for its extension. The CLI's `deform --out-dir` and `export` and the
// viewer's export menu call these, so their files are the same.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "skinning/session.h"

namespace skinning {

// Writes one file per frame as DIR/PREFIXNNNN.obj (frame i of `count`, four
// digits or more), all or nothing: earlier PREFIX*.obj files are replaced only
// when every new one is written (io::OutputFolder). write(i, out) writes frame i.
// Returns the number of stale files of an earlier run that were removed.
int writeFrameFolder(const std::filesystem::path& dir, const std::string& prefix, long long count,
                     const std::function<void(long long, std::ostream&)>& write);

// The session's deformed mesh at each pose as DIR/frame_NNNN.obj (see
// writeFrameFolder). Returns the mean milliseconds of FK + deform per frame;
// `removed` (if given) receives the number of stale frames removed.
double writeObjFrames(Session& session, const std::filesystem::path& dir, const std::vector<PoseParameters>& poses,
                      int* removed = nullptr);

// F frames of the session's animation for a character writer: as a skinned rig
// (`skinned`: the weights and the poses; the bound deformer must declare
// Capabilities::exportsAsSkinnedRig, else Error) or baked (every pose deformed
// by the bound deformer). times: F increasing seconds from 0; poses: F poses.
// keepClips (skinned only): when the character's animation is a clip of node
// animations (an imported file's clip, `all`'s sequence of them, `together`),
// CharacterExport::clips carries them, stretched to times.back(), for writers
// that keep the file's keys and interpolation.
CharacterExport animationExport(Session& session, std::vector<double> times, std::vector<PoseParameters> poses,
                                bool skinned, bool keepClips = false);

// Writes `what` with the character writer registered for the extension of `file`.
void writeCharacterFile(const Registry& registry, const std::filesystem::path& file, const CharacterExport& what);

}  // namespace skinning
