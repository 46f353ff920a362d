#pragma once
// Writes an animated, looping GIF with giflib (Qt cannot write GIF). Each frame
// is quantized to its own 256-color palette with giflib's median cut.
#include <QImage>
#include <QString>

#include <memory>

namespace skinning::gui {

class GifWriter {
 public:
  // Throws skinning::Error if the file cannot be created.
  GifWriter(const QString& path, int width, int height, double framesPerSecond);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // frame is scaled to the writer's size if needed.
  void add(const QImage& frame);
  // Finishes the file; called by the destructor if not called before.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinning::gui
