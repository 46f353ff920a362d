#include "gif_writer.h"

#include <cmath>

#include <gif_lib.h>

#include <algorithm>
#include <vector>

#include "skinning/error.h"
#include "skinning/io/output_file.h"

namespace skinning::gui {

namespace {
// Where giflib's output goes: the encoded stream, written to the file by close().
struct Stream {
  std::string bytes;
  bool failed = false;  // an append threw (out of memory)
};

// giflib's output callback. Returns the count written; a short count makes giflib
// report E_GIF_ERR_WRITE_FAILED.
int appendToStream(GifFileType* gif, const GifByteType* data, int length) {
  auto* stream = static_cast<Stream*>(gif->UserData);
  try {
    stream->bytes.append(reinterpret_cast<const char*>(data), static_cast<std::size_t>(length));
    return length;
  } catch (...) {  // no exception may cross giflib's C frames
    stream->failed = true;
    return 0;
  }
}
}  // namespace

struct GifWriter::Impl {
  std::string path;
  Stream stream;
  GifFileType* gif = nullptr;
  int width = 0, height = 0;
  double seconds = 1;
  int frameCount = 1, added = 0;
  bool first = true;

  // Throws Error naming the file and what failed, with giflib's reason.
  [[noreturn]] void fail(const std::string& what, int code) const {
    const char* reason = stream.failed ? "out of memory" : GifErrorString(code);
    throw Error(path + ": GIF: " + what + " failed" + (reason ? std::string(": ") + reason : std::string()));
  }
  void check(int status, const std::string& what) const {
    if (status == GIF_ERROR) fail(what, gif ? gif->Error : 0);
  }
  void discard() {
    if (!gif) return;
    int ignored = 0;
    EGifCloseFile(gif, &ignored);  // frees the handle whatever it returns
    gif = nullptr;
  }
};

GifWriter::GifWriter(const QString& path, int width, int height, double seconds, int frameCount)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path.toStdString();
  if (width < 1 || height < 1 || width > 65535 || height > 65535)
    throw Error(impl_->path + ": GIF: " + std::to_string(width) + " x " + std::to_string(height) +
                " is not a valid GIF size (1 to 65535 pixels a side)");
  impl_->width = width;
  impl_->height = height;
  if (!(seconds > 0) || !std::isfinite(seconds) || frameCount < 1)
    throw Error(impl_->path + ": GIF: " + std::to_string(frameCount) + " frames over " + std::to_string(seconds) +
                " s is not an animation");
  impl_->seconds = seconds;
  impl_->frameCount = frameCount;
  int error = 0;
  impl_->gif = EGifOpen(&impl_->stream, appendToStream, &error);
  if (!impl_->gif) impl_->fail("starting the stream", error);
  EGifSetGifVersion(impl_->gif, true);
  impl_->check(EGifPutScreenDesc(impl_->gif, width, height, 8, 0, nullptr), "writing the header");
}

GifWriter::~GifWriter() { impl_->discard(); }

int GifWriter::delayCentiseconds(int k) const {
  const double total = 100.0 * impl_->seconds;
  const auto at = [&](int frame) { return std::llround(total * frame / impl_->frameCount); };
  return std::max(2, static_cast<int>(at(k + 1) - at(k)));
}

double GifWriter::playbackSeconds() const {
  long long cs = 0;
  for (int k = 0; k < impl_->frameCount; ++k) cs += delayCentiseconds(k);
  return cs / 100.0;
}

std::size_t GifWriter::size() const { return impl_->stream.bytes.size(); }

void GifWriter::add(const QImage& input) {
  Impl& m = *impl_;
  if (!m.gif) throw Error(m.path + ": GIF writer is closed");
  if (input.isNull()) throw Error(m.path + ": GIF: empty frame");
  if (m.added >= m.frameCount)
    throw Error(m.path + ": GIF: more frames than the " + std::to_string(m.frameCount) + " announced");
  const QImage frame = input.convertToFormat(QImage::Format_RGB888)
                           .scaled(m.width, m.height, Qt::IgnoreAspectRatio, Qt::SmoothTransformation);
  const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
  std::vector<GifByteType> r(n), g(n), b(n), indices(n);
  for (int y = 0; y < m.height; ++y) {
    const uchar* line = frame.constScanLine(y);
    for (int x = 0; x < m.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * m.width + x;
      r[i] = line[3 * x];
      g[i] = line[3 * x + 1];
      b[i] = line[3 * x + 2];
    }
  }
  int colors = 256;
  std::vector<GifColorType> palette(256);
  if (GifQuantizeBuffer(m.width, m.height, &colors, r.data(), g.data(), b.data(), indices.data(), palette.data()) ==
      GIF_ERROR)
    throw Error(m.path + ": GIF: color quantization failed");
  std::unique_ptr<ColorMapObject, void (*)(ColorMapObject*)> map(GifMakeMapObject(256, palette.data()),
                                                                 GifFreeMapObject);
  if (!map) throw Error(m.path + ": GIF: out of memory for the palette");
  if (m.first) {
    // NETSCAPE2.0 application extension: loop forever.
    const unsigned char netscape[] = {'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0'};
    const unsigned char loop[] = {1, 0, 0};
    m.check(EGifPutExtensionLeader(m.gif, APPLICATION_EXT_FUNC_CODE), "writing the loop extension");
    m.check(EGifPutExtensionBlock(m.gif, sizeof netscape, netscape), "writing the loop extension");
    m.check(EGifPutExtensionBlock(m.gif, sizeof loop, loop), "writing the loop extension");
    m.check(EGifPutExtensionTrailer(m.gif), "writing the loop extension");
    m.first = false;
  }
  const int delay = delayCentiseconds(m.added++);
  const unsigned char control[] = {0, static_cast<unsigned char>(delay & 0xff), static_cast<unsigned char>(delay >> 8),
                                   0};
  m.check(EGifPutExtension(m.gif, GRAPHICS_EXT_FUNC_CODE, sizeof control, control), "writing a frame delay");
  m.check(EGifPutImageDesc(m.gif, 0, 0, m.width, m.height, false, map.get()), "writing a frame header");
  for (int y = 0; y < m.height; ++y)
    m.check(EGifPutLine(m.gif, indices.data() + static_cast<std::size_t>(y) * m.width, m.width), "writing a frame");
}

void GifWriter::close() {
  Impl& m = *impl_;
  if (!m.gif) throw Error(m.path + ": GIF writer is closed");
  int error = 0;
  const int status = EGifCloseFile(m.gif, &error);  // writes the trailer and frees the handle
  m.gif = nullptr;
  if (status == GIF_ERROR) m.fail("finishing the stream", error);
  io::writeFileAtomically(m.path, m.stream.bytes);
}

}  // namespace skinning::gui
