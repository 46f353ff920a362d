#include "experiment.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>

#include "skinning/error.h"

namespace skinning::gui {

namespace {

// Reads typed values from one JSON object, naming the file and the key in errors.
class Reader {
 public:
  Reader(const QString& file, QString path, QJsonObject object)
      : file_(file), path_(std::move(path)), object_(std::move(object)) {}

  [[noreturn]] void fail(const QString& key, const QString& problem) const {
    throw Error(file_.toStdString() + ": \"" + (path_.isEmpty() ? key : path_ + "." + key).toStdString() + "\" " +
                problem.toStdString());
  }
  bool has(const QString& key) const { return object_.contains(key); }
  // Fails on the first key of the object that is not one of `known` (a
  // misspelt key must not silently leave its setting at the default).
  void onlyKeys(const QStringList& known) const {
    for (const QString& key : object_.keys())
      if (!known.contains(key)) fail(key, "is not a key here (known: " + known.join(", ") + ")");
  }
  QJsonValue value(const QString& key) const { return object_.value(key); }

  void number(const QString& key, double& out, double lo, double hi) const {
    if (!has(key)) return;
    if (!value(key).isDouble()) fail(key, "must be a number");
    const double x = value(key).toDouble();
    if (!(x >= lo && x <= hi)) fail(key, QString("is %1, outside [%2, %3]").arg(x).arg(lo).arg(hi));
    out = x;
  }
  void integer(const QString& key, int& out, int lo, int hi) const {
    double x = out;
    number(key, x, lo, hi);
    if (x != std::floor(x)) fail(key, "must be an integer");
    out = static_cast<int>(x);
  }
  void boolean(const QString& key, bool& out) const {
    if (!has(key)) return;
    if (!value(key).isBool()) fail(key, "must be true or false");
    out = value(key).toBool();
  }
  void string(const QString& key, QString& out) const {
    if (!has(key)) return;
    if (!value(key).isString()) fail(key, "must be a string");
    out = value(key).toString();
  }
  // A string that must be one of `choices`.
  void choice(const QString& key, QString& out, const QStringList& choices) const {
    QString text = out;
    string(key, text);
    if (!choices.contains(text)) fail(key, "is \"" + text + "\", not one of " + choices.join(", "));
    out = text;
  }
  Reader object(const QString& key) const {
    if (has(key) && !value(key).isObject()) fail(key, "must be an object");
    return Reader(file_, path_.isEmpty() ? key : path_ + "." + key, value(key).toObject());
  }
  QJsonArray array(const QString& key) const {
    if (has(key) && !value(key).isArray()) fail(key, "must be an array");
    return value(key).toArray();
  }
  Reader element(const QString& key, const QJsonArray& array, int i) const {
    const QString at = QString("%1[%2]").arg(key).arg(i);
    if (!array[i].isObject()) fail(at, "must be an object");
    return Reader(file_, path_.isEmpty() ? at : path_ + "." + at, array[i].toObject());
  }
  void method(const QString& key, MethodChoice& out) const {
    if (!has(key)) return;
    const Reader m = object(key);
    m.onlyKeys({"name", "parameters"});
    QString name = QString::fromStdString(out.name);
    m.string("name", name);
    out.name = name.toStdString();
    if (m.has("parameters")) {
      out.parameters.clear();
      for (const QJsonValue& p : m.array("parameters")) {
        if (!p.isString()) m.fail("parameters", "must be an array of \"key=value\" strings");
        out.parameters.push_back(p.toString().toStdString());
      }
    }
  }

 private:
  QString file_, path_;
  QJsonObject object_;
};

QJsonObject methodJson(const MethodChoice& m) {
  QJsonArray parameters;
  for (const auto& p : m.parameters) parameters.append(QString::fromStdString(p));
  return QJsonObject{{"name", QString::fromStdString(m.name)}, {"parameters", parameters}};
}

}  // namespace

ViewerSettings readExperiment(const QString& path) {
  QFile file(path);
  if (!QFileInfo(path).isFile() || !file.open(QIODevice::ReadOnly))
    throw FileError(path.toStdString(), 0, "cannot read the experiment file");
  QJsonParseError parseError;
  const QJsonDocument document = QJsonDocument::fromJson(file.readAll(), &parseError);
  if (parseError.error != QJsonParseError::NoError)
    throw FileError(
        path.toStdString(), 0,
        "not valid JSON at byte " + std::to_string(parseError.offset) + ": " + parseError.errorString().toStdString());
  if (!document.isObject()) throw FileError(path.toStdString(), 0, "the experiment must be a JSON object");
  const Reader root(path, "", document.object());
  root.onlyKeys({"version", "character", "animation", "views", "color", "overlay", "pose", "truth", "obj", "camera",
                 "display", "clip"});
  const QDir folder = QFileInfo(path).absoluteDir();
  auto resolve = [&](QString& p) {
    if (!p.isEmpty() && QFileInfo(p).isRelative()) p = QDir::cleanPath(folder.filePath(p));
  };

  ViewerSettings s;
  int version = 1;
  root.integer("version", version, 1, 1);
  root.string("character", s.dataset);
  resolve(s.dataset);
  QString animation = QString::fromStdString(s.animation);
  root.string("animation", animation);
  s.animation = animation.toStdString();
  if (root.has("views")) {
    const QJsonArray views = root.array("views");
    if (views.isEmpty() || views.size() > kMaxViews)
      root.fail("views", QString("has %1 entries; give 1 to %2").arg(views.size()).arg(kMaxViews));
    s.views.clear();
    for (int i = 0; i < views.size(); ++i) {
      const Reader v = root.element("views", views, i);
      v.onlyKeys({"handles", "solver", "deformer"});
      ViewSpec spec = i > 0 ? s.views.front() : ViewSpec{};
      v.method("handles", spec.handles);
      v.method("solver", spec.solver);
      v.method("deformer", spec.deformer);
      s.views.push_back(spec);
    }
  }
  const Reader color = root.object("color");
  color.onlyKeys({"mode", "bone", "reference", "fixed_range", "lo", "hi"});
  color.string("mode", s.colorMode);
  color.integer("bone", s.bone, 0, 1 << 20);
  color.string("reference", s.reference);
  if (s.reference != "view 1" && s.reference != "truth") color.fail("reference", "must be \"view 1\" or \"truth\"");
  color.boolean("fixed_range", s.fixedRange);
  color.number("lo", s.rangeLo, -1e300, 1e300);
  color.number("hi", s.rangeHi, -1e300, 1e300);
  root.boolean("overlay", s.overlay);
  const Reader pose = root.object("pose");
  pose.onlyKeys({"source", "example", "time", "duration", "pose_file", "bones"});
  pose.string("source", s.poseSource);
  if (!QStringList{"animation", "rest", "example", "stress", "clip"}.contains(s.poseSource))
    pose.fail("source", "must be animation, rest, example, stress or clip");
  pose.integer("example", s.example, 0, 1 << 20);
  pose.number("time", s.time, 0, 1e6);
  pose.number("duration", s.duration, 0, 1e6);
  pose.string("pose_file", s.poseFile);
  resolve(s.poseFile);
  // [{"bone": 3, "twist": 90, "bend": 0, "side": 0}, ...] into per-bone angles.
  auto readBones = [](const Reader& parent, std::vector<BoneRotation>& rotations) {
    if (!parent.has("bones")) return;
    const QJsonArray bones = parent.array("bones");
    for (int i = 0; i < bones.size(); ++i) {
      const Reader b = parent.element("bones", bones, i);
      b.onlyKeys({"bone", "twist", "bend", "side"});
      int bone = 0;
      b.integer("bone", bone, 0, 1 << 20);
      BoneRotation r;
      b.number("twist", r.twist, -360, 360);
      b.number("bend", r.bend, -360, 360);
      b.number("side", r.side, -360, 360);
      if (static_cast<int>(rotations.size()) <= bone) rotations.resize(static_cast<std::size_t>(bone) + 1);
      rotations[static_cast<std::size_t>(bone)] = r;
    }
  };
  readBones(pose, s.boneRotations);
  // The keyed clip: {"keys": [{"time": 0.5, "bones": [...], "root": [x, y, z]}, ...]}.
  if (root.has("clip")) {
    const Reader clip = root.object("clip");
    clip.onlyKeys({"keys"});
    const QJsonArray keys = clip.array("keys");
    for (int i = 0; i < keys.size(); ++i) {
      const Reader k = clip.element("keys", keys, i);
      k.onlyKeys({"time", "bones", "root"});
      PoseKey key;
      k.number("time", key.time, -1e6, 1e6);
      readBones(k, key.bones);
      if (k.has("root")) {
        const QJsonArray root3 = k.array("root");
        if (root3.size() != 3 || !root3[0].isDouble() || !root3[1].isDouble() || !root3[2].isDouble())
          k.fail("root", "must be an array of 3 numbers");
        key.worldTranslation = {root3[0].toDouble(), root3[1].toDouble(), root3[2].toDouble()};
      }
      s.keys.push_back(std::move(key));
    }
  }
  root.string("truth", s.truthMesh);
  resolve(s.truthMesh);
  root.string("obj", s.staticMesh);
  resolve(s.staticMesh);
  if (root.has("camera")) {
    const Reader camera = root.object("camera");
    camera.onlyKeys({"center", "distance", "yaw", "pitch", "orthographic", "zoom"});
    CameraState c;
    if (camera.has("center")) {
      const QJsonArray center = camera.array("center");
      if (center.size() != 3 || !center[0].isDouble() || !center[1].isDouble() || !center[2].isDouble())
        camera.fail("center", "must be an array of 3 numbers");
      c.center = {center[0].toDouble(), center[1].toDouble(), center[2].toDouble()};
    } else {
      c.distance = 0;  // framed to the character, then the angles below
    }
    if (camera.has("center")) camera.number("distance", c.distance, 1e-12, 1e300);
    camera.number("yaw", c.yaw, -1e6, 1e6);
    camera.number("pitch", c.pitch, -89, 89);
    camera.boolean("orthographic", c.orthographic);
    camera.number("zoom", s.zoom, 1e-3, 1e3);
    if (camera.has("center")) {
      s.camera = c;
    } else {
      s.yaw = c.yaw;
      s.pitch = c.pitch;
    }
    s.orthographic = c.orthographic;
  }
  const Reader display = root.object("display");
  display.onlyKeys(
      {"skeleton", "mesh", "wireframe", "flat", "skeleton_on_top", "skeleton_style", "bone_labels", "gizmo"});
  display.choice("gizmo", s.gizmo, kGizmoChoices);
  display.boolean("skeleton", s.showSkeleton);
  display.choice("skeleton_style", s.skeletonStyle, kSkeletonStyles);
  display.choice("bone_labels", s.boneLabels, kBoneLabelChoices);
  display.boolean("mesh", s.showMesh);
  display.boolean("wireframe", s.render.wireframe);
  display.boolean("flat", s.render.flat);
  display.boolean("skeleton_on_top", s.render.skeletonOnTop);
  return s;
}

std::string experimentJson(const ViewerSettings& s) {
  QJsonArray views;
  for (const ViewSpec& v : s.views)
    views.append(QJsonObject{
        {"handles", methodJson(v.handles)}, {"solver", methodJson(v.solver)}, {"deformer", methodJson(v.deformer)}});
  auto bonesJson = [](const std::vector<BoneRotation>& rotations) {
    QJsonArray bones;
    for (std::size_t b = 0; b < rotations.size(); ++b)
      if (!rotations[b].isIdentity())
        bones.append(QJsonObject{{"bone", static_cast<int>(b)},
                                 {"twist", rotations[b].twist},
                                 {"bend", rotations[b].bend},
                                 {"side", rotations[b].side}});
    return bones;
  };
  QJsonObject pose{{"source", s.poseSource},
                   {"example", s.example},
                   {"time", s.time},
                   {"duration", s.duration},
                   {"bones", bonesJson(s.boneRotations)}};
  if (!s.poseFile.isEmpty()) pose["pose_file"] = s.poseFile;
  QJsonObject root{{"version", 1},
                   {"character", s.dataset},
                   {"animation", QString::fromStdString(s.animation)},
                   {"views", views},
                   {"color", QJsonObject{{"mode", s.colorMode},
                                         {"bone", s.bone},
                                         {"reference", s.reference},
                                         {"fixed_range", s.fixedRange},
                                         {"lo", s.rangeLo},
                                         {"hi", s.rangeHi}}},
                   {"overlay", s.overlay},
                   {"pose", pose},
                   {"display", QJsonObject{{"skeleton", s.showSkeleton},
                                           {"mesh", s.showMesh},
                                           {"wireframe", s.render.wireframe},
                                           {"flat", s.render.flat},
                                           {"skeleton_on_top", s.render.skeletonOnTop},
                                           {"skeleton_style", s.skeletonStyle},
                                           {"bone_labels", s.boneLabels},
                                           {"gizmo", s.gizmo}}}};
  if (!s.keys.empty()) {
    QJsonArray keys;
    for (const PoseKey& key : s.keys) {
      QJsonObject k{{"time", key.time}, {"bones", bonesJson(key.bones)}};
      if (!key.worldTranslation.isZero(0))
        k["root"] = QJsonArray{key.worldTranslation.x(), key.worldTranslation.y(), key.worldTranslation.z()};
      keys.append(k);
    }
    root["clip"] = QJsonObject{{"keys", keys}};
  }
  if (!s.truthMesh.isEmpty()) root["truth"] = s.truthMesh;
  if (!s.staticMesh.isEmpty()) root["obj"] = s.staticMesh;
  if (s.camera) {
    const CameraState& c = *s.camera;
    root["camera"] = QJsonObject{{"center", QJsonArray{c.center.x(), c.center.y(), c.center.z()}},
                                 {"distance", c.distance},
                                 {"yaw", c.yaw},
                                 {"pitch", c.pitch},
                                 {"orthographic", c.orthographic}};
  } else {
    root["camera"] = QJsonObject{{"yaw", s.yaw}, {"pitch", s.pitch}, {"orthographic", s.orthographic}};
  }
  return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

}  // namespace skinning::gui
