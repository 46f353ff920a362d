#include "references.h"

#include <QRegularExpression>
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "skinning/error.h"
#include "skinning/io/obj.h"

namespace skinning::gui {

std::optional<ReferenceChoice> parseReference(const QString& text) {
  using Kind = ReferenceChoice::Kind;
  const QString t = text.trimmed();
  if (t.isEmpty()) return ReferenceChoice{};
  if (t == "rest") return ReferenceChoice{Kind::Rest, 0};
  if (t == "truth") return ReferenceChoice{Kind::Truth, 0};
  if (t == "sequence") return ReferenceChoice{Kind::Sequence, 0};
  if (t == "skin") return ReferenceChoice{Kind::Skin, 0};
  static const QRegularExpression indexed(R"(^(view|example)[ :]?(\d{1,6})$)");
  const QRegularExpressionMatch m = indexed.match(t);
  if (!m.hasMatch()) return std::nullopt;
  const int number = m.captured(2).toInt();
  if (m.captured(1) == "view") {
    if (number < 1) return std::nullopt;
    return ReferenceChoice{Kind::View, number - 1};
  }
  return ReferenceChoice{Kind::Example, number};
}

QString referenceText(const ReferenceChoice& choice) {
  using Kind = ReferenceChoice::Kind;
  switch (choice.kind) {
    case Kind::Default:
      return "";
    case Kind::Rest:
      return "rest";
    case Kind::View:
      return QString("view %1").arg(choice.index + 1);
    case Kind::Example:
      return QString("example %1").arg(choice.index);
    case Kind::Truth:
      return "truth";
    case Kind::Sequence:
      return "sequence";
    case Kind::Skin:
      return "skin";
  }
  return "";
}

QString referenceProblem(const ReferenceChoice& choice, int view, int views, const Character& c, bool hasTruth,
                         bool hasSequence) {
  using Kind = ReferenceChoice::Kind;
  switch (choice.kind) {
    case Kind::View:
      if (choice.index == view) return QString("view %1 cannot be its own reference").arg(view + 1);
      if (choice.index >= views)
        return QString("view %1 does not exist (there are %2 views)").arg(choice.index + 1).arg(views);
      return {};
    case Kind::Example:
      if (choice.index >= static_cast<int>(c.examples.size()))
        return QString("example %1 does not exist (the character has %2 example poses)")
            .arg(choice.index)
            .arg(c.examples.size());
      return {};
    case Kind::Truth:
      return hasTruth ? QString() : QString("no ground truth: give --truth FILE.obj (or show an example pose)");
    case Kind::Sequence:
      return hasSequence ? QString() : QString("no truth sequence: give --truth-sequence FOLDER");
    case Kind::Skin:
      return c.weights ? QString() : QString("the character came without its own skin weights (glTF/FBX skin, W.dmat)");
    default:
      return {};
  }
}

QStringList referenceChoices(int view, int views, const Character& c, bool hasTruth, bool hasSequence) {
  using Kind = ReferenceChoice::Kind;
  QStringList out{""};
  std::vector<ReferenceChoice> all{{Kind::Rest, 0}};
  for (int k = 0; k < views; ++k) all.push_back({Kind::View, k});
  for (int j = 0; j < static_cast<int>(c.examples.size()); ++j) all.push_back({Kind::Example, j});
  all.push_back({Kind::Truth, 0});
  all.push_back({Kind::Sequence, 0});
  all.push_back({Kind::Skin, 0});
  for (const ReferenceChoice& r : all)
    if (referenceProblem(r, view, views, c, hasTruth, hasSequence).isEmpty()) out << referenceText(r);
  return out;
}

std::vector<Eigen::MatrixXd> readTruthSequence(const QString& folder, Eigen::Index vertexCount) {
  const std::filesystem::path dir(folder.toStdString());
  if (!std::filesystem::is_directory(dir)) throw Error("truth sequence " + dir.string() + ": not a folder");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".obj") files.push_back(entry.path());
  if (files.empty()) throw Error("truth sequence " + dir.string() + ": the folder holds no .obj file");
  std::sort(files.begin(), files.end());
  std::vector<Eigen::MatrixXd> frames;
  for (const auto& file : files) {
    Eigen::MatrixXd V = io::readObj(file).mesh.V;
    if (V.rows() != vertexCount)
      throw Error("truth sequence " + file.string() + ": " + std::to_string(V.rows()) + " vertices, the mesh has " +
                  std::to_string(vertexCount));
    frames.push_back(std::move(V));
  }
  return frames;
}

int sequenceFrameAt(double t, double duration, int frames) {
  if (frames <= 1 || !(duration > 0)) return 0;
  const double k = std::round(t / duration * (frames - 1));
  return static_cast<int>(std::clamp(k, 0.0, static_cast<double>(frames - 1)));
}

}  // namespace skinning::gui
