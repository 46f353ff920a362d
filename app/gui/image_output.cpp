#include "image_output.h"

#include <QBuffer>
#include <QProcess>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <filesystem>

#include "skinning/error.h"
#include "skinning/io/output_file.h"

namespace skinning::gui {

std::string encodePng(const QImage& image, const std::string& path) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  if (image.isNull() || !buffer.open(QIODevice::WriteOnly) || !image.save(&buffer, "PNG"))
    throw Error(path + ": cannot encode the " + std::to_string(image.width()) + " x " + std::to_string(image.height()) +
                " image as PNG");
  return std::string(bytes.constData(), static_cast<std::size_t>(bytes.size()));
}

void writePng(const QImage& image, const std::string& path) { io::writeFileAtomically(path, encodePng(image, path)); }

void writeMp4(const std::vector<QImage>& frames, double framesPerSecond, const std::string& path) {
  if (frames.empty()) throw Error(path + ": no frames to encode");
  const QString ffmpeg = QStandardPaths::findExecutable("ffmpeg");
  if (ffmpeg.isEmpty()) throw Error(path + ": MP4 needs the ffmpeg program, which is not on PATH (apt install ffmpeg)");
  io::checkWritableFile(path);
  QTemporaryDir stage;
  if (!stage.isValid()) throw Error(path + ": cannot create a temporary folder for the frames");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const QString name = stage.filePath(QString("%1.png").arg(i, 6, 10, QChar('0')));
    if (!frames[i].save(name, "PNG"))
      throw Error(path + ": cannot stage frame " + std::to_string(i) + " in " + stage.path().toStdString() +
                  " (disk full?)");
  }
  // Beside the target, so the rename is atomic; ffmpeg picks the format from -f.
  const std::string partial = path + ".partial";
  QProcess process;
  process.setProcessChannelMode(QProcess::MergedChannels);
  process.start(ffmpeg, {"-y", "-loglevel", "error", "-framerate", QString::number(framesPerSecond), "-i",
                         stage.filePath("%06d.png"), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264",
                         "-pix_fmt", "yuv420p", "-f", "mp4", QString::fromStdString(partial)});
  const bool finished = process.waitForFinished(600000);
  const QString output = QString::fromLocal8Bit(process.readAll()).trimmed();
  if (!finished || process.exitStatus() != QProcess::NormalExit || process.exitCode() != 0) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw Error(path + ": ffmpeg failed" + (output.isEmpty() ? std::string() : ": " + output.right(400).toStdString()));
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  if (error) {
    std::filesystem::remove(partial, error);
    throw Error(path + ": cannot move the encoded video into place");
  }
}

}  // namespace skinning::gui
