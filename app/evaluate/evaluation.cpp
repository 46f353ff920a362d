#include "evaluation.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "skinning/bone_posing.h"
#include "skinning/error.h"
#include "skinning/metrics.h"

namespace skinning::evaluation {

namespace {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return NAN;
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

std::vector<double> absolute(const Eigen::VectorXd& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = std::abs(v(i));
  return out;
}

std::string label(const MethodChoice& m) {
  std::string s = m.name;
  for (const auto& p : m.parameters) s += (s == m.name ? "(" : ",") + p;
  return m.parameters.empty() ? s : s + ")";
}

struct Pose {
  std::string set, name;
  PoseParameters parameters;
  int bone = -1, example = -1;
  double twist = 0, bend = 0;
};

// The poses of one character for the requested sets (loo is handled per cell).
std::vector<Pose> posesOf(const Character& c, const Plan& plan) {
  std::vector<Pose> poses;
  const int K = c.skeleton.boneCount();
  for (const std::string& set : plan.poseSets) {
    if (set == "animation") {
      if (!c.animation) continue;
      const bool clip = c.animation->clip() != nullptr;
      const int n = clip ? 30 : c.animation->frameCount();
      const double D = c.animation->defaultDuration();
      for (int l = 0; l < n; ++l) {
        Pose p{"animation", "frame " + std::to_string(l), {}};
        p.parameters = clip ? c.animation->sample(D * l / std::max(1, n - 1), D) : c.animation->frame(l);
        poses.push_back(std::move(p));
      }
    } else if (set == "stress") {
      std::vector<int> bones = plan.stressBones;
      if (bones.empty())
        for (int b = 0; b < K; ++b) bones.push_back(b);
      const int steps = std::max(2, plan.stressSteps);
      for (int b : bones) {
        if (b < 0 || b >= K) throw Error("stress bone " + std::to_string(b) + " does not exist (" + std::to_string(K) + " bones)");
        for (int i = 0; i < steps; ++i) {
          const double s = 0.5 * i / (steps - 1);  // twist sweep
          Pose p{"stress", "", stressPose(c.skeleton, b, s), b, -1, 360.0 * s, 0.0};
          p.name = "bone " + std::to_string(b) + " twist " + std::to_string(static_cast<int>(p.twist));
          poses.push_back(std::move(p));
        }
        for (int i = 1; i < steps; ++i) {
          // Bend alone (no twist), 0..150 degrees.
          std::vector<BoneRotation> edits(static_cast<std::size_t>(K));
          edits[static_cast<std::size_t>(b)].bend = 150.0 * i / (steps - 1);
          PoseParameters parameters = PoseParameters::rest(K);
          applyBoneRotations(c.skeleton, edits, parameters);
          Pose p{"stress", "", parameters, b, -1, 0.0, edits[static_cast<std::size_t>(b)].bend};
          p.name = "bone " + std::to_string(b) + " bend " + std::to_string(static_cast<int>(p.bend));
          poses.push_back(std::move(p));
        }
      }
    } else if (set == "examples") {
      for (std::size_t j = 0; j < c.examples.size(); ++j)
        poses.push_back({"examples", c.examples[j].name, c.examples[j].pose, -1, static_cast<int>(j)});
    } else if (set != "loo") {
      throw Error("unknown pose set '" + set + "' (animation, stress, examples, loo)");
    }
  }
  return poses;
}

void measure(Row& row, const Character& c, const Eigen::MatrixXd& V, const Eigen::MatrixXd* truth, bool closed,
             const EdgeDistortionMeter& edges) {
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  if (truth) {
    const DistanceSummary s = summarizeDistances(vertexDistances(V, *truth), diagonal);
    row.rmsPercent = s.rmsPercent();
    row.maxPercent = s.maxPercent();
  }
  if (closed) row.volumeRatio = volumeRatio(c.mesh.V, V, c.mesh.F);
  const std::vector<double> area = absolute(vertexAreaChange(c.mesh.V, V, c.mesh.F));
  row.areaChangeP95 = percentile(area, 0.95);
  row.areaChangeMax = area.empty() ? NAN : *std::max_element(area.begin(), area.end());
  const Eigen::VectorXd e = edges(V);
  const std::vector<double> edge(e.data(), e.data() + e.size());
  row.edgeDistortionMean = e.size() ? e.mean() : NAN;
  row.edgeDistortionP95 = percentile(edge, 0.95);
  row.edgeDistortionMax = e.size() ? e.maxCoeff() : NAN;
}

}  // namespace

double twistCollapse(const Character& character, int bone, const SkeletonPose& pose, const Eigen::MatrixXd& posed) {
  const Skeleton& s = character.skeleton;
  const Eigen::Vector3d head = s.heads().row(bone).transpose(), tail = s.tails().row(bone).transpose();
  const double length = (tail - head).norm();
  if (!(length > 0)) return NAN;
  const Eigen::Vector3d axis = (tail - head) / length;
  // The posed axis of the bone: where its transform takes the rest head and tail.
  const auto& X = pose.affine[static_cast<std::size_t>(bone)];
  const Eigen::Vector3d posedHead = X.leftCols<3>() * head + X.col(3), posedTail = X.leftCols<3>() * tail + X.col(3);
  const Eigen::Vector3d posedAxis = (posedTail - posedHead).normalized();
  constexpr int kSlices = 8;
  const double band = 0.25 * length;
  std::vector<double> restSum(kSlices, 0.0), posedSum(kSlices, 0.0);
  std::vector<int> count(kSlices, 0);
  for (Eigen::Index i = 0; i < character.mesh.V.rows(); ++i) {
    const Eigen::Vector3d x = character.mesh.V.row(i).transpose();
    const double along = (x - head).dot(axis);
    if (along < -band || along >= band) continue;
    const int slice = std::clamp(static_cast<int>((along + band) / (2 * band) * kSlices), 0, kSlices - 1);
    const Eigen::Vector3d y = posed.row(i).transpose();
    restSum[slice] += (x - head - along * axis).norm();
    const double posedAlong = (y - posedHead).dot(posedAxis);
    posedSum[slice] += (y - posedHead - posedAlong * posedAxis).norm();
    ++count[slice];
  }
  double smallest = NAN;
  for (int k = 0; k < kSlices; ++k) {
    if (count[k] == 0 || !(restSum[k] > 0)) continue;
    const double ratio = posedSum[k] / restSum[k];
    if (std::isnan(smallest) || ratio < smallest) smallest = ratio;
  }
  return smallest;
}

std::vector<Row> run(const Registry& registry, const Plan& plan, const std::function<void(const std::string&)>& progress) {
  if (plan.characters.empty()) throw Error("evaluate: name at least one character");
  if (plan.deformers.empty()) throw Error("evaluate: name at least one deformer");
  // Every method and parameter is checked before any work.
  for (const auto& d : plan.deformers) registry.deformers.parameters(d.name, d.parameters, "deformer");
  registry.weightSolvers.parameters(plan.solver.name, plan.solver.parameters, "weight solver");
  if (!plan.handles.name.empty()) registry.handleSelectors.parameters(plan.handles.name, plan.handles.parameters, "handle selector");
  for (const auto& set : plan.poseSets)
    if (set != "animation" && set != "stress" && set != "examples" && set != "loo")
      throw Error("unknown pose set '" + set + "' (animation, stress, examples, loo)");

  std::vector<Row> rows;
  for (const std::string& path : plan.characters) {
    Session base(registry, loadCharacter(registry, path));
    const Character& c = base.character();
    const MethodChoice handles{plan.handles.name.empty() ? defaultHandleSelector(c) : plan.handles.name,
                               plan.handles.parameters};
    const auto* solverInfo = registry.weightSolvers.find(plan.solver.name);
    if (!(solverInfo && solverInfo->capabilities.usesCharacterWeights)) base.selectHandles(handles);
    base.solveWeights(plan.solver);
    const std::vector<Pose> poses = posesOf(c, plan);
    const bool closed = isClosedSurface(c.mesh.F);
    const EdgeDistortionMeter edges(c.mesh.V, c.mesh.F);
    const std::string name = std::filesystem::path(path).filename().string();
    for (const MethodChoice& deformer : plan.deformers) {
      const auto& info = registry.deformers.get(deformer.name, "deformer");
      if (info.capabilities.needsExamples && c.examples.empty()) {
        if (progress) progress(name + " / " + deformer.name + ": skipped (needs example poses)");
        continue;
      }
      if (progress) progress(name + " / " + label(deformer) + ": " + std::to_string(poses.size()) + " poses");
      Session cell(registry, c);
      if (base.hasHandles()) cell.setHandles(base.handles());
      cell.setWeights(base.weights());
      cell.bindDeformer(deformer);
      auto rowFor = [&](const std::string& set, const std::string& pose) {
        Row row;
        row.character = name;
        row.handles = base.hasHandles() ? label(handles) : "-";
        row.solver = label(plan.solver);
        row.deformer = label(deformer);
        row.poseSet = set;
        row.pose = pose;
        row.bindMs = cell.bindMilliseconds();
        return row;
      };
      Eigen::MatrixXd V;
      for (const Pose& p : poses) {
        Row row = rowFor(p.set, p.name);
        row.bone = p.bone;
        row.twistDegrees = p.twist;
        row.bendDegrees = p.bend;
        const SkeletonPose pose = forwardKinematics(c.skeleton, p.parameters);
        const auto start = std::chrono::steady_clock::now();
        cell.deform(pose, V);
        row.deformMs = millisecondsSince(start);
        measure(row, c, V, p.example >= 0 ? &c.examples[static_cast<std::size_t>(p.example)].V : nullptr, closed, edges);
        if (p.bone >= 0 && p.bend == 0) row.twistCollapse = twistCollapse(c, p.bone, pose, V);  // twist sweep only
        rows.push_back(std::move(row));
      }
      const bool loo = std::find(plan.poseSets.begin(), plan.poseSets.end(), "loo") != plan.poseSets.end();
      if (loo && info.capabilities.needsExamples && c.examples.size() > 1) {
        for (std::size_t j = 0; j < c.examples.size(); ++j) {
          Character without = c;
          without.examples.erase(without.examples.begin() + static_cast<std::ptrdiff_t>(j));
          Session held(registry, without);
          if (base.hasHandles()) held.setHandles(base.handles());
          held.setWeights(base.weights());
          held.bindDeformer(deformer);
          Row row = rowFor("loo", "without " + c.examples[j].name);
          row.bindMs = held.bindMilliseconds();
          const auto start = std::chrono::steady_clock::now();
          held.deform(c.examples[j].pose, V);
          row.deformMs = millisecondsSince(start);
          measure(row, c, V, &c.examples[j].V, closed, edges);
          rows.push_back(std::move(row));
        }
      }
    }
  }
  return rows;
}

namespace {

std::string number(double x) {
  if (std::isnan(x)) return "";
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", x);
  return text;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += "\"\"";
    else out += ch;
  }
  return out + "\"";
}

struct Column {
  const char* name;
  double Row::*field;
};
const Column kMetrics[] = {{"rms_percent", &Row::rmsPercent},
                           {"max_percent", &Row::maxPercent},
                           {"volume_ratio", &Row::volumeRatio},
                           {"area_change_p95", &Row::areaChangeP95},
                           {"area_change_max", &Row::areaChangeMax},
                           {"edge_distortion_mean", &Row::edgeDistortionMean},
                           {"edge_distortion_p95", &Row::edgeDistortionP95},
                           {"edge_distortion_max", &Row::edgeDistortionMax},
                           {"twist_collapse", &Row::twistCollapse},
                           {"deform_ms", &Row::deformMs},
                           {"bind_ms", &Row::bindMs}};

}  // namespace

std::string toCsv(const std::vector<Row>& rows) {
  std::ostringstream out;
  out << "character,handles,solver,deformer,pose_set,pose,bone,twist_degrees,bend_degrees";
  for (const auto& m : kMetrics) out << ',' << m.name;
  out << '\n';
  for (const Row& r : rows) {
    out << quoted(r.character) << ',' << quoted(r.handles) << ',' << quoted(r.solver) << ',' << quoted(r.deformer) << ','
        << r.poseSet << ',' << quoted(r.pose) << ',' << r.bone << ',' << number(r.twistDegrees) << ','
        << number(r.bendDegrees);
    for (const auto& m : kMetrics) out << ',' << number(r.*(m.field));
    out << '\n';
  }
  return out.str();
}

std::string toJson(const std::vector<Row>& rows) {
  auto str = [](const std::string& s) {
    std::string out = "\"";
    for (char ch : s) {
      if (ch == '"' || ch == '\\') out += '\\';
      out += ch;
    }
    return out + "\"";
  };
  auto num = [](double x) { return std::isnan(x) ? std::string("null") : number(x); };
  std::ostringstream out;
  out << "[\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    out << "  {\"character\": " << str(r.character) << ", \"handles\": " << str(r.handles)
        << ", \"solver\": " << str(r.solver) << ", \"deformer\": " << str(r.deformer) << ", \"pose_set\": "
        << str(r.poseSet) << ", \"pose\": " << str(r.pose) << ", \"bone\": " << r.bone
        << ", \"twist_degrees\": " << num(r.twistDegrees) << ", \"bend_degrees\": " << num(r.bendDegrees);
    for (const auto& m : kMetrics) out << ", \"" << m.name << "\": " << num(r.*(m.field));
    out << (i + 1 < rows.size() ? "},\n" : "}\n");
  }
  out << "]\n";
  return out.str();
}

std::string summaryTable(const std::vector<Row>& rows) {
  // Cells in first-appearance order.
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Row*>> cells;
  for (const Row& r : rows) {
    const std::string key = r.character + " | " + r.deformer + " | " + r.poseSet;
    if (!cells.count(key)) order.push_back(key);
    cells[key].push_back(&r);
  }
  std::ostringstream out;
  out << "| character | deformer | poses | n | RMS to truth % (mean / max) | volume ratio (min) | area change p95 "
         "(max) | edge distortion p95 (max) | twist collapse (min) | deform ms (mean) |\n"
      << "|---|---|---|---|---|---|---|---|---|---|\n";
  auto stat = [](const std::vector<const Row*>& rs, double Row::*field, bool wantMin) {
    double mean = 0, extreme = NAN;
    int n = 0;
    for (const Row* r : rs) {
      const double x = r->*field;
      if (std::isnan(x)) continue;
      mean += x;
      ++n;
      if (std::isnan(extreme) || (wantMin ? x < extreme : x > extreme)) extreme = x;
    }
    return std::pair(n ? mean / n : NAN, extreme);
  };
  auto show = [](double x) {
    if (std::isnan(x)) return std::string("–");
    char text[32];
    std::snprintf(text, sizeof text, "%.4g", x);
    return std::string(text);
  };
  for (const std::string& key : order) {
    const auto& rs = cells[key];
    const Row& first = *rs.front();
    const auto rms = stat(rs, &Row::rmsPercent, false);
    const auto volume = stat(rs, &Row::volumeRatio, true);
    const auto area = stat(rs, &Row::areaChangeP95, false);
    const auto areaMax = stat(rs, &Row::areaChangeMax, false);
    const auto edge = stat(rs, &Row::edgeDistortionP95, false);
    const auto edgeMax = stat(rs, &Row::edgeDistortionMax, false);
    const auto twist = stat(rs, &Row::twistCollapse, true);
    const auto ms = stat(rs, &Row::deformMs, false);
    out << "| " << first.character << " | " << first.deformer << " | " << first.poseSet << " | " << rs.size() << " | "
        << show(rms.first) << " / " << show(rms.second) << " | " << show(volume.second) << " | " << show(area.first)
        << " (" << show(areaMax.second) << ") | " << show(edge.first) << " (" << show(edgeMax.second) << ") | "
        << show(twist.second) << " | " << show(ms.first) << " |\n";
  }
  return out.str();
}

}  // namespace skinning::evaluation
