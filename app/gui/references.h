#pragma once
// What each view is compared with (the difference, signed and weight-difference
// color modes): the text of a reference choice, its checks, and the truth
// sequence (a folder of OBJ frames).
//
//   ""          the default: view 1 (view 1 itself shows zero), or the ground
//               truth for every view when the window's old global choice says so
//   rest        the rest mesh
//   view K      view K (1-based) of the same frame; not the view itself
//   example N   the character's example shape N (0-based)
//   truth       the ground truth: the example's shape at an unedited example
//               pose, else the --truth OBJ
//   sequence    the truth sequence: frame k of the --truth-sequence folder
//               (sequenceFrameAt)
//   skin        the character's own linear blend skinning at the current pose
//               (ownSkinning, core character.h: glTF/FBX skins, W.dmat)
// Accepted spellings: "view2" = "view 2", "example:3" = "example3" = "example 3".
#include <QString>
#include <QStringList>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "skinning/character.h"

namespace skinning::gui {

struct ReferenceChoice {
  enum class Kind { Default, Rest, View, Example, Truth, Sequence, Skin };
  Kind kind = Kind::Default;
  int index = 0;  // View: 0-based view; Example: the example
};

// nullopt for text that names no reference.
std::optional<ReferenceChoice> parseReference(const QString& text);
// The canonical text ("rest", "view 2", "example 0", ...; "" for the default).
QString referenceText(const ReferenceChoice& choice);
// What the choice is for character c: empty if view `view` (0-based) of `views`
// may use it, else why not (the view itself, a missing view, an example out of
// range, no truth mesh or sequence loaded, no own weights).
QString referenceProblem(const ReferenceChoice& choice, int view, int views, const Character& c, bool hasTruth,
                         bool hasSequence);
// The choices view `view` of `views` can take for c, as referenceText (the
// default first), for the window's combo boxes.
QStringList referenceChoices(int view, int views, const Character& c, bool hasTruth, bool hasSequence);

// The OBJ files of `folder` (*.obj, in lexicographic order of their names, so
// name them with zero-padded numbers), each #V x 3. Throws Error naming the
// folder when it has none, and the file for an unreadable one or a wrong vertex
// count.
std::vector<Eigen::MatrixXd> readTruthSequence(const QString& folder, Eigen::Index vertexCount);
// The frame of a sequence of L frames shown at time t of an animation of
// `duration` seconds: frame k belongs to time k / (L - 1) * duration, and t
// shows the nearest one, round(t / duration * (L - 1)), clamped to [0, L - 1].
int sequenceFrameAt(double t, double duration, int frames);

}  // namespace skinning::gui
