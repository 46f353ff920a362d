#pragma once
// Writes an animated, looping GIF with giflib (Qt cannot write GIF). Each frame
// is quantized to its own 256-color palette with giflib's median cut.
//
// The GIF is encoded in memory; close() writes it with io::writeFileAtomically,
// so the file at `path` is either the complete new GIF or, if anything failed
// (encoding, a full disk, a file-size limit, an exception before close()), the
// file that was there before, byte for byte.
#include <QImage>
#include <QString>

#include <memory>
#include <string>

namespace skinning::gui {

class GifWriter {
 public:
  // Throws skinning::Error if giflib cannot start the stream or the size is not
  // a valid GIF size. Nothing is written to `path` before close().
  GifWriter(const QString& path, int width, int height, double framesPerSecond);
  // Without a successful close(), discards the encoded frames: `path` is left as it was.
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // frame is scaled to the writer's size if needed. Throws Error on an encoding failure.
  void add(const QImage& frame);
  // Finishes the stream and writes the file atomically; throws Error naming the
  // file if any step fails. The writer is closed afterwards either way.
  void close();
  // Bytes encoded so far (the whole file after close()).
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skinning::gui
