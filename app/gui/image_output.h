#pragma once
// Writing the viewer's pictures: PNG encoded in memory and written atomically,
// and MP4 through the ffmpeg program (frames staged as PNG in a temporary
// folder, the video written beside the target and renamed into place).
#include <QImage>
#include <QString>
#include <string>
#include <vector>

namespace skinning::gui {

// The image as PNG bytes. Throws Error naming `path` if it cannot be encoded.
std::string encodePng(const QImage& image, const std::string& path);
// Writes `image` to `path` as PNG, all or nothing. Throws Error.
void writePng(const QImage& image, const std::string& path);
// Encodes the frames (all the same size) as H.264 MP4 at `framesPerSecond` with
// ffmpeg (found on PATH). Throws Error when ffmpeg is missing or fails (its
// last output lines in the message); the target is untouched then.
void writeMp4(const std::vector<QImage>& frames, double framesPerSecond, const std::string& path);

}  // namespace skinning::gui
