#include "skinning/reference_frames.h"

#include <algorithm>

#include "skinning/error.h"

namespace skinning {

std::vector<PoseParameters> referencePoses(const Animation& animation) {
  std::vector<PoseParameters> poses;
  if (animation.clip()) {
    const double D = animation.defaultDuration();
    for (int l = 0; l < kClipReferenceSamples; ++l)
      poses.push_back(animation.sample(D * l / std::max(1, kClipReferenceSamples - 1), D));
  } else {
    for (int l = 0; l < animation.frameCount(); ++l) poses.push_back(animation.frame(l));
  }
  return poses;
}

}  // namespace skinning
