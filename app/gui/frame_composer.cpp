#include "frame_composer.h"

#include <QDir>
#include <QFileInfo>
#include <QRegularExpression>
#include <QStringList>
#include <algorithm>
#include <chrono>

#include "colors.h"
#include "references.h"
#include "skinning/error.h"
#include "skinning/metrics.h"
#include "skinning/own_skinning.h"

namespace skinning::gui {

namespace {

// Appends `part` in one color to a colored mesh.
void append(Mesh& into, Eigen::MatrixXd& colors, const Mesh& part, const Eigen::RowVector3d& color) {
  Mesh both;
  both.V.resize(into.V.rows() + part.V.rows(), 3);
  both.V << into.V, part.V;
  both.F.resize(into.F.rows() + part.F.rows(), 3);
  both.F << into.F, (part.F.array() + static_cast<int>(into.V.rows())).matrix();
  colors.conservativeResize(both.V.rows(), 3);
  colors.bottomRows(part.V.rows()) = color.replicate(part.V.rows(), 1);
  into = std::move(both);
}

// Bone radius of the thin skeleton against the full one.
constexpr double kThinSkeletonScale = 0.35;
constexpr float kThinSkeletonAlpha = 0.35f;

// The skeleton at `pose` as one colored triangle mesh, the selected bone in blue;
// thin: bones and joints at kThinSkeletonScale of the full radius.
void skeletonDrawing(const Character& c, const SkeletonPose& pose, int selected, bool thin, Mesh& bones,
                     Eigen::MatrixXd& boneColors) {
  Eigen::MatrixXd heads, tails;
  posedBones(c.skeleton, pose, heads, tails);
  const double radius = (thin ? kThinSkeletonScale : 1.0) * 0.006 * boundingBoxDiagonal(c.mesh.V);
  bones = skeletonMesh(heads, tails, radius);
  boneColors = Eigen::RowVector3d(0.95, 0.55, 0.1).replicate(bones.V.rows(), 1);
  // Parent links: a thin grey line from a parent's tail to a child's head where
  // they do not meet (imported rigs such as big_vegas), so the skeleton reads as one figure.
  std::vector<std::pair<int, int>> links;  // (parent, child)
  const double gap = 1e-3 * boundingBoxDiagonal(c.mesh.V);
  for (int k = 0; k < c.skeleton.boneCount(); ++k)
    if (const int p = c.skeleton.parent(k); p >= 0 && (tails.row(p) - heads.row(k)).norm() > gap)
      links.emplace_back(p, k);
  if (!links.empty()) {
    Eigen::MatrixXd from(static_cast<Eigen::Index>(links.size()), 3), to(static_cast<Eigen::Index>(links.size()), 3);
    for (std::size_t l = 0; l < links.size(); ++l) {
      from.row(static_cast<Eigen::Index>(l)) = tails.row(links[l].first);
      to.row(static_cast<Eigen::Index>(l)) = heads.row(links[l].second);
    }
    append(bones, boneColors, skeletonMesh(from, to, 0.3 * radius, 6), Eigen::RowVector3d(0.55, 0.55, 0.55));
  }
  if (selected >= 0 && selected < heads.rows()) {
    append(bones, boneColors, skeletonMesh(heads.row(selected), tails.row(selected), 1.6 * radius),
           Eigen::RowVector3d(0.1, 0.45, 0.95));
  }
}

// Each bone's number at the middle of the bone at `pose`, in the bone's color.
std::vector<Label> boneNumberLabels(const Character& c, const SkeletonPose& pose) {
  Eigen::MatrixXd heads, tails;
  posedBones(c.skeleton, pose, heads, tails);
  std::vector<Label> labels;
  for (Eigen::Index k = 0; k < heads.rows(); ++k)
    labels.push_back({0.5 * (heads.row(k) + tails.row(k)).transpose(), QString::number(k),
                      toQColor(boneColor(static_cast<int>(k)))});
  return labels;
}

}  // namespace

bool thinSkeleton(const QString& style, ColorMode mode, int views) {
  if (style == "thin") return true;
  if (style == "full") return false;
  return comparesWithReference(mode) || views > 1;
}

SkeletonLook skeletonLook(const QString& style, ColorMode mode, int views) {
  SkeletonLook look;
  look.shown = style != "none";
  look.thin = style != "translucent" && thinSkeleton(style, mode, views);
  look.alpha = look.thin || style == "translucent" ? kThinSkeletonAlpha : 1.0f;
  return look;
}

bool showsBoneLabels(const QString& choice, ColorMode mode) {
  if (choice == "on") return true;
  if (choice == "off") return false;
  return mode == ColorMode::Handles || mode == ColorMode::Bones;
}

QString displayName(const QString& path) {
  QString trimmed = QDir::fromNativeSeparators(path);
  while (trimmed.size() > 1 && trimmed.endsWith('/')) trimmed.chop(1);
  const QString name = QFileInfo(trimmed).fileName();
  return name.isEmpty() ? trimmed : name;
}

QString withoutPaths(const QString& text) {
  // A path starts a word with '/' or '~/' and runs to a space, quote, colon, comma or bracket.
  static const QRegularExpression path(R"((?<![\w.~])~?/(?:[^\s/:'",;()\[\]]+/*)+)");
  QString out;
  qsizetype at = 0;
  for (auto it = path.globalMatch(text); it.hasNext();) {
    const QRegularExpressionMatch m = it.next();
    out += text.mid(at, m.capturedStart() - at) + displayName(m.captured());
    at = m.capturedEnd();
  }
  return out + text.mid(at);
}

QString methodLabel(const Registry& r, const std::string& kind, const MethodChoice& choice) {
  const std::vector<ParameterSpec>* specs = nullptr;
  if (kind == "deformer") {
    if (const auto* info = r.deformers.find(choice.name)) specs = &info->parameters;
  } else if (kind == "solver") {
    if (const auto* info = r.weightSolvers.find(choice.name)) specs = &info->parameters;
  } else if (const auto* info = r.handleSelectors.find(choice.name)) {
    specs = &info->parameters;
  }
  QStringList changed;
  if (specs) {
    const ParameterSet defaults(*specs);
    for (const auto& a : choice.parameters) {
      const auto eq = a.find('=');
      if (eq == std::string::npos) continue;
      ParameterSet current = defaults;
      try {
        current.set(a.substr(0, eq), a.substr(eq + 1));
      } catch (...) {
        continue;
      }
      const std::string key = a.substr(0, eq);
      if (current.toText(key) == defaults.toText(key)) continue;
      const auto spec =
          std::find_if(specs->begin(), specs->end(), [&](const ParameterSpec& p) { return p.name == key; });
      const bool file = spec != specs->end() && spec->type == ParameterType::FilePath;
      changed << (file ? QString::fromStdString(key) + "=" + displayName(QString::fromStdString(a.substr(eq + 1)))
                       : QString::fromStdString(a));
    }
  }
  const QString name = QString::fromStdString(choice.name);
  return changed.isEmpty() ? name : name + " (" + changed.join(", ") + ")";
}

void FrameComposer::resolveReference(const FrameInput& in, int i, ViewFrame& frame, bool& skinDone) {
  using Kind = ReferenceChoice::Kind;
  const Character& c = *in.character;
  const QString& text = in.views[static_cast<std::size_t>(i)].reference;
  const std::optional<ReferenceChoice> choice = parseReference(text);
  if (!choice) {
    frame.referenceError = QString("'%1' names no reference").arg(text);
    return;
  }
  const int views = static_cast<int>(in.views.size());
  const bool sequence = in.truthSequence && !in.truthSequence->empty();
  frame.referenceError = referenceProblem(*choice, i, views, c, in.truth != nullptr, sequence);
  if (!frame.referenceError.isEmpty()) return;
  switch (choice->kind) {
    case Kind::Default:
      break;
    case Kind::Rest:
      frame.reference = &c.mesh.V;
      frame.referenceName = "rest";
      break;
    case Kind::View:
      frame.referenceView = choice->index;
      frame.referenceName = QString("view %1").arg(choice->index + 1);
      break;
    case Kind::Example:
      frame.reference = &c.examples[static_cast<std::size_t>(choice->index)].V;
      frame.referenceName = QString("example %1 (%2)")
                                .arg(choice->index)
                                .arg(QString::fromStdString(c.examples[static_cast<std::size_t>(choice->index)].name));
      break;
    case Kind::Truth:
      frame.reference = in.truth;
      frame.referenceName = in.truthName.isEmpty() ? QString("truth") : in.truthName;
      break;
    case Kind::Sequence: {
      const int k = sequenceFrameAt(in.time, in.duration, static_cast<int>(in.truthSequence->size()));
      frame.reference = &(*in.truthSequence)[static_cast<std::size_t>(k)];
      frame.referenceName = QString("%1 frame %2").arg(in.truthSequenceName).arg(k);
      break;
    }
    case Kind::Skin:
      if (!skinDone) {
        try {
          ownSkin_ = ownSkinning(c, in.pose);
        } catch (...) {
          ownSkin_.resize(0, 3);
          frame.referenceError = QString::fromStdString(currentExceptionMessage());
        }
        skinDone = true;
      }
      if (ownSkin_.rows() != c.mesh.V.rows()) {
        if (frame.referenceError.isEmpty()) frame.referenceError = "the character's own skinning failed";
        return;
      }
      frame.reference = &ownSkin_;
      frame.referenceName = "own skin";
      break;
  }
}

void FrameComposer::reset() {
  closedSurface_.reset();
  edgeMeter_.reset();
  crossingMeter_.reset();
  restSection_.reset();
}

ComposedFrame FrameComposer::compose(const FrameInput& in) {
  const Character& c = *in.character;
  const Registry& registry = *in.registry;
  const int n = static_cast<int>(in.views.size());
  const bool staticMesh = in.staticMesh && in.staticMesh->rows() > 0;
  // A static mesh (--obj) has no known pose: the animation's skeleton would not match it.
  const bool showSkeleton = in.showSkeleton && !staticMesh;
  ComposedFrame out;
  out.overlay = in.overlay && n >= 2;
  out.views.resize(static_cast<std::size_t>(n));
  auto hasSession = [&](int i) { return in.ready && in.views[static_cast<std::size_t>(i)].session != nullptr; };

  const auto deformStart = std::chrono::steady_clock::now();
  const SkeletonPose pose = forwardKinematics(c.skeleton, in.pose);
  const SkeletonLook look = skeletonLook(in.skeletonStyle, in.mode, n);
  const bool thin = look.thin;
  out.skeletonAlpha = look.alpha;
  if (showSkeleton) skeletonDrawing(c, pose, in.bone, thin, out.skeleton, out.skeletonColors);
  const bool labels = showsBoneLabels(in.boneLabels, in.mode) && !staticMesh;
  if (labels) out.boneLabels = boneNumberLabels(c, pose);

  // Deform every view.
  std::vector<QString> names(static_cast<std::size_t>(n)), failures(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const ComposerView& view = in.views[static_cast<std::size_t>(i)];
    ComposedView& result = out.views[static_cast<std::size_t>(i)];
    result.V.resize(0, 3);
    if (!hasSession(i)) continue;
    names[static_cast<std::size_t>(i)] = methodLabel(registry, "deformer", view.spec.deformer);
    if (staticMesh) {
      result.V = *in.staticMesh;
      continue;
    }
    if (!view.frameError.isEmpty()) {
      failures[static_cast<std::size_t>(i)] = view.frameError;
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    try {
      view.session->deform(pose, result.V);  // checks the shape and that every coordinate is finite
      result.deformMilliseconds = millisecondsSince(start);
    } catch (...) {
      result.V.resize(0, 3);
      result.newFrameError = QString::fromStdString(currentExceptionMessage());
      failures[static_cast<std::size_t>(i)] = result.newFrameError;
    }
  }
  out.timing.deform = millisecondsSince(deformStart);

  // Colors, legends and readouts for all views at once (shared ranges).
  const auto colorStart = std::chrono::steady_clock::now();
  ColoringInput coloring;
  coloring.mode = in.mode;
  coloring.rest = &c.mesh;
  coloring.bone = in.bone;
  coloring.range = in.range;
  if (!closedSurface_) closedSurface_ = isClosedSurface(c.mesh.F);
  coloring.closed = closedSurface_;
  if (in.mode == ColorMode::Edges && !edgeMeter_)
    edgeMeter_ = std::make_unique<EdgeDistortionMeter>(c.mesh.V, c.mesh.F);
  coloring.edgeMeter = edgeMeter_.get();
  coloring.checkSelfIntersections = in.checkSelfIntersections;
  if (in.checkSelfIntersections && !crossingMeter_)
    crossingMeter_ = std::make_unique<SelfIntersectionMeter>(c.mesh.V, c.mesh.F);
  coloring.crossingMeter = crossingMeter_.get();
  if (in.reference) {
    coloring.reference = in.reference;
    coloring.referenceName = in.referenceName;
  }
  const bool compares = comparesWithReference(in.mode);
  bool skinDone = false;
  for (int i = 0; i < n; ++i) {
    ComposedView& result = out.views[static_cast<std::size_t>(i)];
    result.deformed = result.V.rows() == c.mesh.V.rows();
    ViewFrame frame;
    if (compares) resolveReference(in, i, frame, skinDone);
    if (result.deformed) frame.V = &result.V;
    if (const Session* s = hasSession(i) ? in.views[static_cast<std::size_t>(i)].session : nullptr) {
      if (s->hasHandles()) frame.handles = &s->handles();
      if (s->hasWeights()) frame.weights = &s->weights();
    }
    coloring.views.push_back(frame);
  }
  std::vector<ViewColoring> colorings = colorViews(coloring);
  for (int i = 0; i < n; ++i)
    out.views[static_cast<std::size_t>(i)].coloring = std::move(colorings[static_cast<std::size_t>(i)]);
  out.timing.color = millisecondsSince(colorStart);
  composeSlice(in, pose, out);

  // Captions, and the rest skeleton for the views that show the rest mesh.
  const QString stale = in.busy ? "[updating: the methods are being set up]\n" : QString();
  for (int i = 0; i < n; ++i) {
    ComposedView& result = out.views[static_cast<std::size_t>(i)];
    result.shown = !(out.overlay && i > 0);
    if (!result.shown) continue;
    const bool needsRest = !result.deformed && (showSkeleton || labels);
    if (needsRest && out.restSkeleton.V.rows() == 0 && out.restBoneLabels.empty()) {
      const SkeletonPose rest = forwardKinematics(c.skeleton, PoseParameters::rest(c.skeleton.boneCount()));
      if (showSkeleton) skeletonDrawing(c, rest, in.bone, thin, out.restSkeleton, out.restSkeletonColors);
      if (labels) out.restBoneLabels = boneNumberLabels(c, rest);
    }

    // A view of its own skeleton style.
    if (i < static_cast<int>(in.viewSkeletonStyles.size()) && !staticMesh) {
      const QString& style = in.viewSkeletonStyles[static_cast<std::size_t>(i)];
      const SkeletonLook own = skeletonLook(style, in.mode, n);
      if (!style.isEmpty() && style != "default" && (!(own == look) || !showSkeleton)) {
        result.ownSkeleton = true;
        result.skeletonAlpha = own.alpha;
        if (own.shown) {
          const SkeletonPose at =
              result.deformed ? pose : forwardKinematics(c.skeleton, PoseParameters::rest(c.skeleton.boneCount()));
          skeletonDrawing(c, at, in.bone, own.thin, result.skeleton, result.skeletonColors);
        }
      }
    }

    const QString header = QString("view %1: %2").arg(i + 1).arg(names[static_cast<std::size_t>(i)]);
    if (!in.ready) {
      if (in.busy) {
        result.caption = QString("view %1: computing handles, weights and binding...").arg(i + 1);
      } else if (!in.setupError.isEmpty()) {
        result.caption = "set-up failed: " + withoutPaths(in.setupError) + "\nChange a method or a parameter to retry.";
        result.captionColor = Qt::red;
      }
      continue;
    }
    if (!failures[static_cast<std::size_t>(i)].isEmpty()) {
      result.caption = QString(
                           "%1\ndeformation failed: %2\nShowing the rest pose; change a method or a parameter "
                           "to retry.")
                           .arg(header, withoutPaths(failures[static_cast<std::size_t>(i)]));
      result.captionColor = Qt::red;
      continue;
    }
    QString& caption = result.caption;
    if (staticMesh) {
      caption = in.staticMeshName;
    } else if (!in.showMesh) {
      caption = QString("skeleton   t = %1 s of %2 s").arg(in.time, 0, 'f', 2).arg(in.duration, 0, 'g', 3);
    } else {
      const ViewSpec& spec = in.views[static_cast<std::size_t>(i)].spec;
      // Deterministic text only (timings go to the timing line), so equal states give equal pictures.
      // Modes that show the set-up (handles, weights) name only what they show (no deformer; the time
      // only when the pose is not the rest pose).
      const bool handlesOnly = in.mode == ColorMode::Handles || in.mode == ColorMode::Handle;
      const bool weightsOnly = in.mode == ColorMode::Weights || in.mode == ColorMode::Bones ||
                               in.mode == ColorMode::Influences || in.mode == ColorMode::WeightDifference ||
                               in.mode == ColorMode::WeightDifferenceAll;
      const QString at = in.atRest ? QString() : QString("   t = %1 s").arg(in.time, 0, 'f', 2);
      const QString handlesText = spec.handles.name.empty()
                                      ? QString("no handles")
                                      : methodLabel(registry, "handles", spec.handles) + " handles";
      if (handlesOnly) {
        caption = stale + QString("view %1: %2%3").arg(i + 1).arg(handlesText, at);
      } else if (weightsOnly) {
        caption = stale + QString("view %1: %2 weights, %3%4")
                              .arg(i + 1)
                              .arg(methodLabel(registry, "solver", spec.solver), handlesText, at);
      } else {
        caption = stale + header;
      }
      if (out.overlay) caption += QString("  +  view 2: %1 (orange, translucent)").arg(names[1]);
      if (!handlesOnly && !weightsOnly) {
        caption += QString("\n%1, %2 weights   t = %3 s")
                       .arg(handlesText, methodLabel(registry, "solver", spec.solver))
                       .arg(in.time, 0, 'f', 2);
      }
      if (!result.coloring.readout.isEmpty()) caption += "\n" + result.coloring.readout;
      if (out.slice.on) caption += "\n" + sectionReadout(result.section);
    }
  }
  return out;
}

}  // namespace skinning::gui
