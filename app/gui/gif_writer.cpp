#include "gif_writer.h"

#include <gif_lib.h>

#include <cstdio>
#include <vector>

#include "skinning/error.h"

namespace skinning::gui {

struct GifWriter::Impl {
  std::FILE* file = nullptr;
  GifFileType* gif = nullptr;
  int width = 0, height = 0;
  int delayCentiseconds = 4;
  bool first = true;
};

namespace {
int writeToFile(GifFileType* gif, const GifByteType* data, int length) {
  return static_cast<int>(
      std::fwrite(data, 1, static_cast<std::size_t>(length), static_cast<std::FILE*>(gif->UserData)));
}
}  // namespace

GifWriter::GifWriter(const QString& path, int width, int height, double fps) : impl_(std::make_unique<Impl>()) {
  impl_->width = width;
  impl_->height = height;
  impl_->delayCentiseconds = std::max(2, static_cast<int>(100.0 / std::max(fps, 1.0) + 0.5));
  // Through a callback on our own FILE*: EGifOpenFileName creates files with mode 0600.
  impl_->file = std::fopen(path.toLocal8Bit().constData(), "wb");
  if (!impl_->file) throw Error(path.toStdString() + ": cannot open for writing");
  int error = 0;
  impl_->gif = EGifOpen(impl_->file, writeToFile, &error);
  if (!impl_->gif) throw Error(path.toStdString() + ": " + GifErrorString(error));
  EGifSetGifVersion(impl_->gif, true);
  if (EGifPutScreenDesc(impl_->gif, width, height, 8, 0, nullptr) == GIF_ERROR)
    throw Error(path.toStdString() + ": cannot write the GIF header");
}

GifWriter::~GifWriter() {
  try {
    close();
  } catch (...) {
  }
}

void GifWriter::add(const QImage& input) {
  if (!impl_->gif) throw Error("GIF writer is closed");
  const QImage frame = input.convertToFormat(QImage::Format_RGB888)
                           .scaled(impl_->width, impl_->height, Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
  const std::size_t n = static_cast<std::size_t>(impl_->width) * impl_->height;
  std::vector<GifByteType> r(n), g(n), b(n), indices(n);
  for (int y = 0; y < impl_->height; ++y) {
    const uchar* line = frame.constScanLine(y);
    for (int x = 0; x < impl_->width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * impl_->width + x;
      r[i] = line[3 * x];
      g[i] = line[3 * x + 1];
      b[i] = line[3 * x + 2];
    }
  }
  int colors = 256;
  std::vector<GifColorType> palette(256);
  if (GifQuantizeBuffer(impl_->width, impl_->height, &colors, r.data(), g.data(), b.data(), indices.data(),
                        palette.data()) == GIF_ERROR)
    throw Error("GIF: color quantization failed");
  ColorMapObject* map = GifMakeMapObject(256, palette.data());
  if (impl_->first) {
    // NETSCAPE2.0 application extension: loop forever.
    const unsigned char netscape[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
    const unsigned char loop[] = {1, 0, 0};
    EGifPutExtensionLeader(impl_->gif, APPLICATION_EXT_FUNC_CODE);
    EGifPutExtensionBlock(impl_->gif, sizeof netscape, netscape);
    EGifPutExtensionBlock(impl_->gif, sizeof loop, loop);
    EGifPutExtensionTrailer(impl_->gif);
    impl_->first = false;
  }
  const unsigned char control[] = {0, static_cast<unsigned char>(impl_->delayCentiseconds & 0xff),
                                   static_cast<unsigned char>(impl_->delayCentiseconds >> 8), 0};
  EGifPutExtension(impl_->gif, GRAPHICS_EXT_FUNC_CODE, sizeof control, control);
  const bool ok = EGifPutImageDesc(impl_->gif, 0, 0, impl_->width, impl_->height, false, map) != GIF_ERROR;
  bool linesOk = ok;
  for (int y = 0; linesOk && y < impl_->height; ++y)
    linesOk =
        EGifPutLine(impl_->gif, indices.data() + static_cast<std::size_t>(y) * impl_->width, impl_->width) != GIF_ERROR;
  GifFreeMapObject(map);
  if (!linesOk) throw Error("GIF: writing a frame failed");
}

void GifWriter::close() {
  if (impl_->gif) {
    int error = 0;
    EGifCloseFile(impl_->gif, &error);
    impl_->gif = nullptr;
  }
  if (impl_->file) {
    std::fclose(impl_->file);
    impl_->file = nullptr;
  }
}

}  // namespace skinning::gui
