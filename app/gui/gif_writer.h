#pragma once
// Writes an animated, looping GIF with giflib (Qt cannot write GIF). Each frame
// is quantized to its own 256-color palette with giflib's median cut.
//
// Timing: GIF frame delays are whole centiseconds. A GIF of N frames that
// claims D seconds gets delays that add up to exactly round(100 D) cs: frame k
// shows for round(100 D (k + 1) / N) - round(100 D k / N) cs, so one loop plays
// D seconds to the 10 ms unit even when 100 D / N is not a whole number (15
// frames per second would otherwise round to 7 cs and play 5% fast). Delays
// below 2 cs are raised to 2, because viewers show shorter ones as 10 cs; then
// the GIF plays longer and playbackSeconds() says by how much.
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
  // frameCount frames will be added, together playing `seconds` (> 0).
  GifWriter(const QString& path, int width, int height, double seconds, int frameCount);
  // Without a successful close(), discards the encoded frames: `path` is left as it was.
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // frame is scaled to the writer's size if needed. Throws Error on an encoding
  // failure and for more frames than announced.
  void add(const QImage& frame);
  // The delay of frame k in centiseconds, and the length of one loop in seconds.
  int delayCentiseconds(int k) const;
  double playbackSeconds() const;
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
