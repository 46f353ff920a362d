#pragma once
// What the texture and checker color modes need from a character, checked once per character:
// its texture coordinates (Character::textureCoordinates, #V x 2) and, for the texture mode, its base-colour
// texture (Character::baseColorTexture) decoded with QImage.
//
//   characterSurface(c, name)  decodes the texture; name (the file, for messages) is what the reasons name
//   unavailableReason(mode, s) why `mode` cannot show the character, empty when it can (and for every other mode)
#include <QImage>
#include <QString>

#include "color_modes.h"
#include "skinning/character.h"

namespace skinning::gui {

struct CharacterSurface {
  bool hasCoordinates = false;
  QImage texture;          // the decoded base-colour texture; null when there is none or it does not decode
  QString textureProblem;  // why the texture mode cannot be used (empty: it can)
  QString checkerProblem;  // why the checker mode cannot be used
};

CharacterSurface characterSurface(const Character& c, const QString& name);
QString unavailableReason(ColorMode mode, const CharacterSurface& surface);

}  // namespace skinning::gui
