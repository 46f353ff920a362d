// The viewer's experiment file: core's ExperimentFile (read and written in
// core/src/io/experiment_file.cpp) converted to and from ViewerSettings.
#include "experiment.h"

#include <algorithm>

#include "metrics_timeline.h"
#include "references.h"
#include "skinning/error.h"

namespace skinning::gui {

namespace {

template <class T>
void take(const std::optional<T>& value, T& out) {
  if (value) out = *value;
}
void take(const std::optional<std::string>& value, QString& out) {
  if (value) out = QString::fromStdString(*value);
}
std::optional<std::string> given(const QString& text) {
  return text.isEmpty() ? std::nullopt : std::optional<std::string>(text.toStdString());
}

}  // namespace

ViewerSettings settingsOf(const ExperimentFile& e, const std::string& name, const std::vector<int>& methods) {
  ViewerSettings s;
  if (!e.characters.empty()) s.dataset = QString::fromStdString(e.characters.front());
  take(e.animation, s.animation);
  const int count = static_cast<int>(e.methods.size());
  if (methods.empty()) {
    if (count > kMaxViews)
      throw Error(name + ": " + std::to_string(count) + " methods, the viewer shows at most " +
                  std::to_string(kMaxViews) + " (pick some with --methods, e.g. --methods 1,3)");
    s.views = e.methods.empty() ? std::vector<ViewSpec>{{e.defaults.handles, e.defaults.solver, {}}} : e.methods;
  } else {
    if (static_cast<int>(methods.size()) > kMaxViews)
      throw Error("--methods: " + std::to_string(methods.size()) + " methods, the viewer shows at most " +
                  std::to_string(kMaxViews));
    s.views.clear();
    for (int m : methods) {
      if (m < 1 || m > std::max(count, 1))
        throw Error("--methods: method " + std::to_string(m) + " is not in " + name + " (it has " +
                    std::to_string(count) + " methods, numbered from 1)");
      s.views.push_back(e.methods.empty() ? ViewSpec{e.defaults.handles, e.defaults.solver, {}}
                                          : e.methods[static_cast<std::size_t>(m - 1)]);
    }
  }
  take(e.color.mode, s.colorMode);
  take(e.color.bone, s.bone);
  take(e.color.reference, s.reference);
  if (e.color.references) {
    // Per view: the picked methods' references (with --methods, the K of "view K" is the file's numbering).
    const std::vector<std::string>& all = *e.color.references;
    const int views = static_cast<int>(s.views.size());
    for (int i = 0; i < views; ++i) {
      const int m = methods.empty() ? i : methods[static_cast<std::size_t>(i)] - 1;
      const QString text =
          m < static_cast<int>(all.size()) ? QString::fromStdString(all[static_cast<std::size_t>(m)]) : QString();
      const auto choice = parseReference(text);
      if (!choice)
        throw Error(name + ": \"color.references\"[" + std::to_string(m) + "]: \"" + text.toStdString() +
                    "\" names no reference (\"\", rest, view K, example N, truth, sequence, skin)");
      s.viewReferences.push_back(referenceText(*choice));
    }
  }
  take(e.color.fixedRange, s.fixedRange);
  take(e.color.lo, s.rangeLo);
  take(e.color.hi, s.rangeHi);
  take(e.color.checkerScale, s.checkerScale);
  take(e.overlay, s.overlay);
  take(e.pose.source, s.poseSource);
  take(e.pose.example, s.example);
  take(e.pose.time, s.time);
  take(e.pose.duration, s.duration);
  take(e.pose.poseFile, s.poseFile);
  if (e.pose.bones)
    for (const ExperimentBoneRotation& b : *e.pose.bones) {
      const auto k = static_cast<std::size_t>(b.bone);
      if (s.boneRotations.size() <= k) s.boneRotations.resize(k + 1);
      s.boneRotations[k] = b.rotation;
    }
  take(e.truth, s.truthMesh);
  take(e.truthSequence, s.truthSequence);
  take(e.obj, s.staticMesh);
  // A camera with a center is the saved camera; without one the view is framed
  // to the character, then turned by yaw and pitch.
  const CameraState defaults;
  if (e.camera.center) {
    CameraState c;
    c.center = *e.camera.center;
    take(e.camera.distance, c.distance);
    take(e.camera.yaw, c.yaw);
    take(e.camera.pitch, c.pitch);
    take(e.camera.orthographic, c.orthographic);
    s.camera = c;
  } else if (e.camera.yaw || e.camera.pitch || e.camera.orthographic || e.camera.zoom || e.camera.distance) {
    s.yaw = e.camera.yaw.value_or(defaults.yaw);
    s.pitch = e.camera.pitch.value_or(defaults.pitch);
  }
  take(e.camera.orthographic, s.orthographic);
  take(e.camera.zoom, s.zoom);
  take(e.display.skeleton, s.showSkeleton);
  take(e.display.skeletonStyle, s.skeletonStyle);
  take(e.display.boneLabels, s.boneLabels);
  take(e.display.mesh, s.showMesh);
  take(e.display.wireframe, s.render.wireframe);
  take(e.display.flat, s.render.flat);
  take(e.display.skeletonOnTop, s.render.skeletonOnTop);
  take(e.slice.on, s.slice.on);
  take(e.slice.at, s.slice.at);
  if (e.slice.tilt) {
    s.slice.tiltA = e.slice.tilt->x();
    s.slice.tiltB = e.slice.tilt->y();
  }
  // The metrics panel: names of timelineMetrics(), the samples 0 or >= 2.
  if (e.metrics.shown)
    for (const std::string& key : *e.metrics.shown) {
      if (!parseTimelineMetric(key)) {
        std::string known;
        for (const auto& info : timelineMetrics()) known += (known.empty() ? "" : ", ") + std::string(info.key);
        throw Error(name + ": \"metrics.shown\": '" + key + "' is not a metric (" + known + ")");
      }
      if (!s.metrics.contains(QString::fromStdString(key))) s.metrics << QString::fromStdString(key);
    }
  take(e.metrics.samples, s.metricsSamples);
  if (s.metricsSamples == 1) throw Error(name + ": \"metrics.samples\": 1; give 0 (the default) or 2 or more");
  if (e.display.viewSkeletons) {
    // One per method of the file; with --methods, those of the picked ones.
    const std::vector<std::string>& styles = *e.display.viewSkeletons;
    for (const std::string& style : styles)
      if (!kViewSkeletonStyles.contains(QString::fromStdString(style)))
        throw Error(name + ": \"display.view_skeletons\": \"" + style + "\" is not one of " +
                    kViewSkeletonStyles.join(", ").toStdString());
    s.viewSkeletonStyles.clear();
    for (std::size_t i = 0; i < s.views.size(); ++i) {
      const std::size_t from = methods.empty() ? i : static_cast<std::size_t>(methods[i] - 1);
      s.viewSkeletonStyles.push_back(from < styles.size() ? QString::fromStdString(styles[from]) : "default");
    }
  }
  take(e.display.gizmo, s.gizmo);
  if (e.clip.keys)
    for (const ExperimentKey& k : *e.clip.keys) {
      PoseKey key;
      key.time = k.time;
      key.worldTranslation = k.root.value_or(Eigen::Vector3d::Zero());
      for (const ExperimentBoneRotation& b : k.bones) {
        const auto bone = static_cast<std::size_t>(b.bone);
        if (key.bones.size() <= bone) key.bones.resize(bone + 1);
        key.bones[bone] = b.rotation;
      }
      s.keys.push_back(std::move(key));
    }
  return s;
}

ViewerSettings readExperiment(const QString& path, const std::vector<int>& methods) {
  return settingsOf(readExperimentFile(path.toStdString()), path.toStdString(), methods);
}

ExperimentFile experimentOf(const ViewerSettings& s) {
  ExperimentFile e;
  if (!s.dataset.isEmpty()) e.characters = {s.dataset.toStdString()};
  e.animation = s.animation;
  e.methods = s.views;
  e.color = {s.colorMode.toStdString(),
             s.bone,
             s.reference.toStdString(),
             s.fixedRange,
             s.rangeLo,
             s.rangeHi,
             {},
             s.checkerScale};
  if (std::any_of(s.viewReferences.begin(), s.viewReferences.end(), [](const QString& r) { return !r.isEmpty(); })) {
    e.color.references.emplace();
    for (std::size_t i = 0; i < s.views.size(); ++i)
      e.color.references->push_back(i < s.viewReferences.size() ? s.viewReferences[i].toStdString() : std::string());
  }
  e.overlay = s.overlay;
  std::vector<ExperimentBoneRotation> bones;
  for (std::size_t b = 0; b < s.boneRotations.size(); ++b)
    if (!s.boneRotations[b].isIdentity()) bones.push_back({static_cast<int>(b), s.boneRotations[b]});
  e.pose = {s.poseSource.toStdString(), s.example, s.time, s.duration, given(s.poseFile), bones};
  e.truth = given(s.truthMesh);
  e.truthSequence = given(s.truthSequence);
  e.obj = given(s.staticMesh);
  if (s.camera) {
    const CameraState& c = *s.camera;
    e.camera = {c.center, c.distance, c.yaw, c.pitch, std::nullopt, c.orthographic};
  } else {
    e.camera = {std::nullopt, std::nullopt, s.yaw, s.pitch, std::nullopt, s.orthographic};
  }
  if (s.zoom != 1.0) e.camera.zoom = s.zoom;
  e.display = {s.showSkeleton,
               s.showMesh,
               s.render.wireframe,
               s.render.flat,
               s.render.skeletonOnTop,
               s.skeletonStyle.toStdString(),
               s.boneLabels.toStdString(),
               std::nullopt,
               s.gizmo.toStdString()};
  for (const QString& style : s.viewSkeletonStyles)
    if (style != "default" && !style.isEmpty()) {
      e.display.viewSkeletons.emplace();
      for (std::size_t i = 0; i < s.views.size(); ++i)
        e.display.viewSkeletons->push_back(i < s.viewSkeletonStyles.size() && !s.viewSkeletonStyles[i].isEmpty()
                                               ? s.viewSkeletonStyles[i].toStdString()
                                               : std::string("default"));
      break;
    }
  e.slice = {s.slice.on, s.slice.at, Eigen::Vector2d(s.slice.tiltA, s.slice.tiltB)};
  if (!s.metrics.isEmpty() || s.metricsSamples > 0) {
    std::vector<std::string> shown;
    for (const QString& key : s.metrics) shown.push_back(key.toStdString());
    e.metrics = {shown, s.metricsSamples};
  }
  if (!s.keys.empty()) {
    e.clip.keys.emplace();
    for (const PoseKey& key : s.keys) {
      ExperimentKey k{key.time, {}, std::nullopt};
      for (std::size_t b = 0; b < key.bones.size(); ++b)
        if (!key.bones[b].isIdentity()) k.bones.push_back({static_cast<int>(b), key.bones[b]});
      if (!key.worldTranslation.isZero(0)) k.root = key.worldTranslation;
      e.clip.keys->push_back(std::move(k));
    }
  }
  return e;
}

std::string experimentJson(const ViewerSettings& settings) { return experimentFileJson(experimentOf(settings)); }

}  // namespace skinning::gui
