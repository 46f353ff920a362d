#include "character_surface.h"

namespace skinning::gui {

namespace {

// The decoded image, or a null image with `why` set.
QImage decode(const EncodedImage& image, QString& why) {
  QImage decoded;
  if (!image.encoded.empty()) {
    const QString type = QString::fromStdString(image.mimeType).section('/', 1).toUpper();
    decoded = QImage::fromData(image.encoded.data(), static_cast<int>(image.encoded.size()),
                               type.isEmpty() ? nullptr : type.toLatin1().constData());
    if (decoded.isNull()) decoded = QImage::fromData(image.encoded.data(), static_cast<int>(image.encoded.size()));
  } else if (!image.file.empty()) {
    decoded = QImage(QString::fromStdString(image.file.string()));
  }
  if (decoded.isNull())
    why = QString("its base-colour texture (%1, %2, %3 bytes) cannot be decoded")
              .arg(QString::fromStdString(image.name))
              .arg(image.mimeType.empty() ? QString("unknown type") : QString::fromStdString(image.mimeType))
              .arg(image.encoded.size());
  return decoded;
}

}  // namespace

CharacterSurface characterSurface(const Character& c, const QString& name) {
  CharacterSurface s;
  s.hasCoordinates =
      c.textureCoordinates && c.textureCoordinates->rows() == c.mesh.vertexCount() && c.textureCoordinates->cols() == 2;
  if (!s.hasCoordinates) {
    s.checkerProblem = name + " has no texture coordinates (UVs)";
    s.textureProblem = s.checkerProblem;
    return s;
  }
  if (!c.baseColorTexture) {
    s.textureProblem = name + " has no base-colour texture";
    return s;
  }
  QString why;
  s.texture = decode(*c.baseColorTexture, why);
  if (s.texture.isNull()) s.textureProblem = name + ": " + why;
  return s;
}

QString unavailableReason(ColorMode mode, const CharacterSurface& surface) {
  if (mode == ColorMode::Texture) return surface.textureProblem;
  if (mode == ColorMode::Checker) return surface.checkerProblem;
  return {};
}

}  // namespace skinning::gui
