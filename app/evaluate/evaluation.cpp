#include "evaluation.h"
#include "plan_file.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include "skinning/bone_posing.h"
#include "skinning/error.h"
#include "skinning/io/output_file.h"
#include "skinning/metrics.h"
#include "skinning/parallel.h"
#include "skinning/plugin/registry.h"
#include "skinning/self_intersections.h"

namespace skinning::evaluation {

namespace {

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return NAN;
  const std::size_t k =
      std::min(values.size() - 1, static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

std::vector<double> absolute(const Eigen::VectorXd& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) out[static_cast<std::size_t>(i)] = std::abs(v(i));
  return out;
}

struct Pose {
  std::string set, name;
  PoseParameters parameters;
  int bone = -1, example = -1;
  double twist = 0, bend = 0;
  std::shared_ptr<const Eigen::MatrixXd> truth{};  // a reference shape other than an example (set "reference")
};

// The character's own skinning at a pose: sum_k w_ik (A_k x_i + c_k) with the
// weights that came with the file (glTF/FBX skin, W.dmat), i.e. what the file's
// own viewers show (the glTF specification's formula).
Eigen::MatrixXd ownSkinning(const Character& c, const PoseParameters& parameters) {
  const SkeletonPose pose = forwardKinematics(c.skeleton, parameters);
  const Eigen::MatrixXd& W = *c.weights;
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(c.mesh.V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector4d x = c.mesh.V.row(i).transpose().homogeneous();
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      if (W(i, k) != 0) V.row(i) += W(i, k) * (pose.affine[static_cast<std::size_t>(k)] * x).transpose();
  }
  return V;
}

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
        if (b < 0 || b >= K)
          throw Error("stress bone " + std::to_string(b) + " does not exist (" + std::to_string(K) + " bones)");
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
    } else if (set == "reference") {
      // The character's animation played with its own weights: the reference a
      // researcher compares a re-skinning against (characters with weights only).
      if (!c.animation || !c.weights) continue;
      const bool clip = c.animation->clip() != nullptr;
      const int n = clip ? 30 : c.animation->frameCount();
      const double D = c.animation->defaultDuration();
      for (int l = 0; l < n; ++l) {
        Pose p{"reference", "frame " + std::to_string(l), {}};
        p.parameters = clip ? c.animation->sample(D * l / std::max(1, n - 1), D) : c.animation->frame(l);
        p.truth = std::make_shared<const Eigen::MatrixXd>(ownSkinning(c, p.parameters));
        poses.push_back(std::move(p));
      }
    } else if (set == "examples") {
      for (std::size_t j = 0; j < c.examples.size(); ++j)
        poses.push_back({"examples", c.examples[j].name, c.examples[j].pose, -1, static_cast<int>(j)});
    } else if (set != "loo") {
      throw Error("unknown pose set '" + set + "' (animation, stress, examples, loo, reference)");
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
    // Angle between the vertex normals of the result and of the ground truth.
    const Eigen::MatrixXd N = vertexNormals(V, c.mesh.F), T = vertexNormals(*truth, c.mesh.F);
    double sum = 0, largest = 0;
    int counted = 0;
    for (Eigen::Index i = 0; i < N.rows(); ++i) {
      const double nn = N.row(i).norm(), tt = T.row(i).norm();
      if (!(nn > 0) || !(tt > 0)) continue;  // a vertex in no (non-degenerate) triangle
      const double angle = std::acos(std::clamp(N.row(i).dot(T.row(i)) / (nn * tt), -1.0, 1.0)) * 180.0 / M_PI;
      sum += angle;
      largest = std::max(largest, angle);
      ++counted;
    }
    if (counted) {
      row.normalDeviationMean = sum / counted;
      row.normalDeviationMax = largest;
    }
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

namespace {

// One character's shared data: its weights (solved once) and what every cell
// of it needs.
struct Prepared {
  std::shared_ptr<Workbench> bench;  // the character, its handles and weights (cached)
  std::vector<MethodSet> setups;     // plan.methods resolved for this character
  std::vector<Pose> poses;
  bool closed = false;
  std::unique_ptr<EdgeDistortionMeter> edges;
  std::unique_ptr<SelfIntersectionMeter> crossings;  // Plan::selfIntersections only
  std::string name;
};

// Evaluates one cell (a character and plan.methods[method]) into `rows`.
void evaluateCell(const Registry& registry, const Plan& plan, const Prepared& prepared, std::size_t method,
                  std::vector<Row>& rows) {
  const Character& c = prepared.bench->character();
  const MethodSet& setup = prepared.setups[method];
  const MethodChoice& deformer = setup.deformer;
  const auto& info = registry.deformers.get(deformer.name, "deformer");
  const std::unique_ptr<Session> bound = prepared.bench->session(setup);
  Session& cell = *bound;
  auto rowFor = [&](const std::string& set, const std::string& pose, double bindMs) {
    Row row;
    row.character = prepared.name;
    row.handles = setup.handles.name.empty() ? "-" : methodLabel(setup.handles);
    row.solver = methodLabel(setup.solver);
    row.deformer = methodLabel(deformer);
    row.poseSet = set;
    row.pose = pose;
    row.vertices = static_cast<int>(c.mesh.V.rows());
    row.faces = static_cast<int>(c.mesh.F.rows());
    row.bindMs = bindMs;
    return row;
  };
  // Methods that stitch per-face transforms (Poisson) declare the per-frame
  // residual of the fit, recorded with each pose.
  constexpr const char* kStitchingResidual = "stitching residual";
  const auto& frameStatistics = info.capabilities.frameStatistics;
  const bool declaresStitchingResidual =
      std::find(frameStatistics.begin(), frameStatistics.end(), kStitchingResidual) != frameStatistics.end();
  Eigen::MatrixXd V;
  for (const Pose& p : prepared.poses) {
    Row row = rowFor(p.set, p.name, cell.bindMilliseconds());
    row.bone = p.bone;
    row.twistDegrees = p.twist;
    row.bendDegrees = p.bend;
    const SkeletonPose pose = forwardKinematics(c.skeleton, p.parameters);
    const auto start = std::chrono::steady_clock::now();
    cell.deform(pose, V);
    row.deformMs = millisecondsSince(start);
    const Eigen::MatrixXd* truth = p.example >= 0 ? &c.examples[static_cast<std::size_t>(p.example)].V
                                   : p.truth      ? p.truth.get()
                                                  : nullptr;
    measure(row, c, V, truth, prepared.closed, *prepared.edges);
    if (p.bone >= 0 && p.bend == 0)
      row.twistCollapse = twistCollapse(
          c.mesh.V, V, c.skeleton.heads().row(p.bone).transpose(), c.skeleton.tails().row(p.bone).transpose(),
          pose.affine[static_cast<std::size_t>(p.bone)].leftCols<3>());  // twist sweep only
    if (declaresStitchingResidual)
      if (const auto residual = findStatistic(cell.deformer().statistics(), kStitchingResidual))
        row.stitchingResidual = *residual;
    if (prepared.crossings) row.selfIntersectingFaces = (*prepared.crossings)(V);
    rows.push_back(std::move(row));
  }
  const bool loo = std::find(plan.poseSets.begin(), plan.poseSets.end(), "loo") != plan.poseSets.end();
  if (!loo || !info.capabilities.needsExamples || c.examples.size() < 2) return;
  for (std::size_t j = 0; j < c.examples.size(); ++j) {
    const std::unique_ptr<Session> heldOut = prepared.bench->weightedSession(setup);
    Session& held = *heldOut;
    held.leaveOutExample(static_cast<int>(j));
    held.bindDeformer(deformer);
    Row row = rowFor("loo", "without " + c.examples[j].name, held.bindMilliseconds());
    const auto start = std::chrono::steady_clock::now();
    held.deform(c.examples[j].pose, V);
    row.deformMs = millisecondsSince(start);
    measure(row, c, V, &c.examples[j].V, prepared.closed, *prepared.edges);
    if (prepared.crossings) row.selfIntersectingFaces = (*prepared.crossings)(V);
    rows.push_back(std::move(row));
  }
}

}  // namespace

namespace {

void checkPlan(const Registry& registry, const Plan& plan) {
  if (plan.characters.empty()) throw Error("evaluate: name at least one character");
  if (plan.methods.empty()) throw Error("evaluate: name at least one method (deformer)");
  // Every named method and parameter is checked before any work (the
  // defaults are checked per character by Workbench::resolve).
  for (const MethodSet& m : plan.methods) {
    if (!m.deformer.name.empty()) registry.deformers.parameters(m.deformer.name, m.deformer.parameters, "deformer");
    if (!m.solver.name.empty()) registry.weightSolvers.parameters(m.solver.name, m.solver.parameters, "weight solver");
    if (!m.handles.name.empty())
      registry.handleSelectors.parameters(m.handles.name, m.handles.parameters, "handle selector");
  }
  for (const auto& set : plan.poseSets)
    if (set != "animation" && set != "stress" && set != "examples" && set != "loo" && set != "reference")
      throw Error("unknown pose set '" + set + "' (animation, stress, examples, loo, reference)");
}

// A character of the plan with its handles and weights.
Prepared prepare(const Registry& registry, const Plan& plan, const std::string& path) {
  Prepared p;
  p.bench = Workbench::create(registry, std::make_shared<const Character>(loadCharacter(registry, path)));
  const Character& c = p.bench->character();
  for (const MethodSet& m : plan.methods) {
    p.setups.push_back(p.bench->resolve(m));
    // Once per distinct (handles, solver), before the cells share them: the
    // workbench returns the cached weights for a pair already solved.
    p.bench->weights(p.setups.back().handles, p.setups.back().solver);
  }
  p.poses = posesOf(c, plan);
  p.closed = isClosedSurface(c.mesh.F);
  p.edges = std::make_unique<EdgeDistortionMeter>(c.mesh.V, c.mesh.F);
  if (plan.selfIntersections) p.crossings = std::make_unique<SelfIntersectionMeter>(c.mesh.V, c.mesh.F);
  p.name = std::filesystem::path(path).filename().string();
  return p;
}

bool skipped(const Registry& registry, const Character& c, const MethodChoice& deformer) {
  const std::string name = deformer.name.empty() ? kDefaultDeformer : deformer.name;
  return registry.deformers.get(name, "deformer").capabilities.needsExamples && c.examples.empty();
}

std::string defaultedLabel(const MethodChoice& m) { return m.name.empty() ? "default" : methodLabel(m); }

}  // namespace

namespace {

// ---- the per-cell cache (Plan::cacheDir) ----------------------------------------

// What a character's reader can have read, as "name size hash;" for each
// regular file: for a folder every regular file in it (recursively, sorted by
// name); for a file (glTF, FBX, ...) the file and every regular file beside it
// in its folder (buffers, textures), as the files a reader follows are not
// listed. Hashes are FNV-1a 64 over the bytes: the course's inputs are a few MB.
// Files a reader reaches outside that folder (../x.bin) are not covered.
std::string inputFingerprint(const std::string& character, const std::filesystem::path& cacheDir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root = fs::is_directory(character, ec) ? fs::path(character) : fs::path(character).parent_path();
  const fs::path rootOrDot = root.empty() ? fs::path(".") : root;
  const fs::path cache = cacheDir.empty() ? fs::path() : fs::weakly_canonical(cacheDir, ec);
  std::vector<fs::path> files;
  if (fs::is_directory(character, ec)) {
    for (auto it = fs::recursive_directory_iterator(rootOrDot, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      if (it->is_directory(ec) && !cache.empty() && fs::weakly_canonical(it->path(), ec) == cache) {
        it.disable_recursion_pending();  // the cache itself, when kept in the character's folder
        continue;
      }
      if (it->is_regular_file(ec)) files.push_back(it->path());
    }
  } else {
    for (const auto& entry : fs::directory_iterator(rootOrDot, ec))
      if (entry.is_regular_file(ec)) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::ostringstream out;
  out << "files:";  // never empty (empty marks a character that changed while read)
  std::vector<char> buffer(1 << 16);
  for (const auto& file : files) {
    std::uint64_t hash = 14695981039346656037ull;
    std::uint64_t size = 0;
    std::ifstream in(file, std::ios::binary);
    while (in) {
      in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      const std::streamsize n = in.gcount();
      for (std::streamsize k = 0; k < n; ++k) {
        hash ^= static_cast<unsigned char>(buffer[static_cast<std::size_t>(k)]);
        hash *= 1099511628211ull;
      }
      size += static_cast<std::uint64_t>(n);
    }
    out << fs::relative(file, rootOrDot, ec).string() << ' ' << size << ' ' << std::hex << hash << std::dec << ';';
  }
  return out.str();
}

// Everything that determines a cell's rows (not the timings): the plan's
// methods and parameters, the plugin API version and what the character's
// reader read (inputFingerprint, taken once per character and run).
std::string cellKey(const Plan& plan, const std::string& character, const std::string& fingerprint,
                    const MethodSet& method) {
  std::ostringstream key;
  key << "v8|api" << SKINNING_PLUGIN_API_VERSION << '|' << plan.selfIntersections << '|' << character << '|'
      << fingerprint << '|' << methodLabel(method.handles) << '|' << methodLabel(method.solver) << '|'
      << methodLabel(method.deformer) << '|' << plan.stressSteps;
  for (const auto& set : plan.poseSets) key << '|' << set;
  for (int b : plan.stressBones) key << "|b" << b;
  char name[40];
  std::snprintf(name, sizeof name, "cell_%016zx.rows", std::hash<std::string>{}(key.str()));
  return name;
}

std::string clean(std::string text) {
  std::replace(text.begin(), text.end(), '\t', ' ');
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

double Row::*const kNumbers[] = {&Row::twistDegrees,
                                 &Row::bendDegrees,
                                 &Row::rmsPercent,
                                 &Row::maxPercent,
                                 &Row::normalDeviationMean,
                                 &Row::normalDeviationMax,
                                 &Row::volumeRatio,
                                 &Row::areaChangeP95,
                                 &Row::areaChangeMax,
                                 &Row::edgeDistortionMean,
                                 &Row::edgeDistortionP95,
                                 &Row::edgeDistortionMax,
                                 &Row::twistCollapse,
                                 &Row::stitchingResidual,
                                 &Row::selfIntersectingFaces,
                                 &Row::deformMs,
                                 &Row::bindMs};

// One row per line, tab-separated, numbers with 17 digits (read back exactly).
std::string serialize(const std::vector<Row>& rows) {
  std::ostringstream out;
  char text[40];
  for (const Row& r : rows) {
    out << clean(r.character) << '\t' << clean(r.handles) << '\t' << clean(r.solver) << '\t' << clean(r.deformer)
        << '\t' << clean(r.poseSet) << '\t' << clean(r.pose) << '\t' << r.bone << '\t' << r.vertices << '\t' << r.faces;
    for (double Row::*field : kNumbers) {
      std::snprintf(text, sizeof text, "%.17g", r.*field);
      out << '\t' << text;
    }
    out << '\n';
  }
  return out.str();
}

// The rows of a cache file, or false when it is missing or unreadable (then
// the cell is evaluated again).
bool deserialize(const std::filesystem::path& file, std::vector<Row>& rows) {
  std::ifstream in(file);
  if (!in) return false;
  std::vector<Row> read;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream parts(line);
    for (std::string field; std::getline(parts, field, '\t');) fields.push_back(field);
    if (fields.size() != 9 + std::size(kNumbers)) return false;
    Row r;
    r.character = fields[0], r.handles = fields[1], r.solver = fields[2], r.deformer = fields[3];
    r.poseSet = fields[4], r.pose = fields[5];
    try {
      r.bone = std::stoi(fields[6]);
      r.vertices = std::stoi(fields[7]);
      r.faces = std::stoi(fields[8]);
      for (std::size_t k = 0; k < std::size(kNumbers); ++k)
        r.*kNumbers[k] = std::strtod(fields[9 + k].c_str(), nullptr);
    } catch (...) {
      return false;
    }
    read.push_back(std::move(r));
  }
  rows = std::move(read);
  return true;
}

}  // namespace

std::vector<std::string> methodLabels(const std::vector<MethodSet>& methods) {
  bool same = true;
  for (const MethodSet& m : methods)
    same = same && methodLabel(m.handles) == methodLabel(methods.front().handles) &&
           methodLabel(m.solver) == methodLabel(methods.front().solver);
  std::vector<std::string> labels;
  for (const MethodSet& m : methods)
    labels.push_back(same ? defaultedLabel(m.deformer)
                          : defaultedLabel(m.deformer) + " with " + defaultedLabel(m.handles) + " handles, " +
                                defaultedLabel(m.solver) + " weights");
  return labels;
}

std::vector<CellId> cells(const Registry& registry, const Plan& plan) {
  checkPlan(registry, plan);
  const std::vector<std::string> labels = methodLabels(plan.methods);
  std::vector<CellId> ids;
  for (std::size_t i = 0; i < plan.characters.size(); ++i) {
    const Character c = loadCharacter(registry, plan.characters[i]);
    for (std::size_t m = 0; m < plan.methods.size(); ++m)
      if (!skipped(registry, c, plan.methods[m].deformer))
        ids.push_back({static_cast<int>(i), static_cast<int>(m),
                       std::filesystem::path(plan.characters[i]).filename().string() + " / " + labels[m]});
  }
  return ids;
}

std::vector<Row> runCell(const Registry& registry, const Plan& plan, const CellId& cell) {
  checkPlan(registry, plan);
  if (cell.character < 0 || cell.character >= static_cast<int>(plan.characters.size()) || cell.method < 0 ||
      cell.method >= static_cast<int>(plan.methods.size()))
    throw Error("evaluate: cell (" + std::to_string(cell.character) + ", " + std::to_string(cell.method) +
                ") is not in the plan");
  const Prepared prepared = prepare(registry, plan, plan.characters[static_cast<std::size_t>(cell.character)]);
  std::vector<Row> rows;
  evaluateCell(registry, plan, prepared, static_cast<std::size_t>(cell.method), rows);
  return rows;
}

std::vector<Row> run(const Registry& registry, const Plan& plan,
                     const std::function<void(const std::string&)>& progress) {
  checkPlan(registry, plan);
  // Characters and their weights, one after the other (a weight solve uses the
  // machine by itself; cells are many and small).
  std::vector<Prepared> prepared;
  // What each character's reader reads, before and after it reads: a character
  // edited meanwhile is evaluated but neither read from nor written to the cache.
  std::vector<std::string> fingerprints;
  for (const std::string& path : plan.characters) {
    const std::string before = plan.cacheDir.empty() ? std::string() : inputFingerprint(path, plan.cacheDir);
    prepared.push_back(prepare(registry, plan, path));
    const std::string after = plan.cacheDir.empty() ? std::string() : inputFingerprint(path, plan.cacheDir);
    fingerprints.push_back(before == after ? before : std::string());
  }
  // The cells, in grid order; each is evaluated by one worker into its own slot,
  // so the rows (and the CSV) do not depend on the number of workers.
  struct Cell {
    const Prepared* character;
    std::size_t method;
    std::vector<Row> rows;
    std::exception_ptr error;
    std::string cacheFile;  // empty without a cache
    bool fromCache = false;
  };
  const std::vector<std::string> labels = methodLabels(plan.methods);
  std::vector<Cell> cells;
  for (const Prepared& p : prepared)
    for (std::size_t m = 0; m < plan.methods.size(); ++m) {
      if (skipped(registry, p.bench->character(), plan.methods[m].deformer)) {
        if (progress) progress(p.name + " / " + labels[m] + ": skipped (needs example poses)");
        continue;
      }
      cells.push_back({&p, m, {}, nullptr, {}, false});
    }
  if (!plan.cacheDir.empty()) {
    std::filesystem::create_directories(plan.cacheDir);
    for (Cell& cell : cells) {
      const std::size_t i = static_cast<std::size_t>(cell.character - prepared.data());
      if (fingerprints[i].empty()) continue;  // changed while read: not cached
      cell.cacheFile =
          (plan.cacheDir / cellKey(plan, plan.characters[i], fingerprints[i], plan.methods[cell.method])).string();
      cell.fromCache = deserialize(cell.cacheFile, cell.rows);
    }
  }
  // Cells are tasks of one parallel loop (grain 1) on at most `workers` threads;
  // the kernels inside a cell run their own loops in the same thread pool, so the
  // two levels share the cores instead of oversubscribing them.
  const int workers =
      std::max(1, std::min<int>(plan.workers > 0 ? plan.workers : threadCount(), static_cast<int>(cells.size())));
  std::mutex reporting;
  std::size_t done = 0;
  const auto started = std::chrono::steady_clock::now();
  auto evaluate = [&](std::size_t k) {
    Cell& cell = cells[k];
    if (!cell.fromCache) {
      try {
        evaluateCell(registry, plan, *cell.character, cell.method, cell.rows);
        if (!cell.cacheFile.empty()) io::writeFileAtomically(cell.cacheFile, serialize(cell.rows));
      } catch (...) {
        cell.error = std::current_exception();
      }
    }
    if (progress) {
      std::lock_guard<std::mutex> lock(reporting);
      ++done;
      const double elapsed = millisecondsSince(started) / 1000.0;
      const double eta = elapsed / static_cast<double>(done) * static_cast<double>(cells.size() - done);
      char text[96];
      std::snprintf(text, sizeof text, "[%zu/%zu cells, %.1f s, ETA %.1f s] ", done, cells.size(), elapsed, eta);
      progress(text + cell.character->name + " / " + labels[cell.method] + ": " + std::to_string(cell.rows.size()) +
               " poses" +
               (cell.error       ? " FAILED"
                : cell.fromCache ? " (done in an earlier run)"
                                 : ""));
    }
  };
  withThreadLimit(workers, [&] {
    parallelFor(static_cast<std::int64_t>(cells.size()), 1, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t k = b; k < e; ++k) evaluate(static_cast<std::size_t>(k));
    });
  });
  std::vector<Row> rows;
  for (Cell& cell : cells) {
    if (cell.error) std::rethrow_exception(cell.error);  // the first failed cell in grid order
    for (Row& r : cell.rows) rows.push_back(std::move(r));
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
    if (ch == '"')
      out += "\"\"";
    else
      out += ch;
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
                           {"normal_deviation_mean_degrees", &Row::normalDeviationMean},
                           {"normal_deviation_max_degrees", &Row::normalDeviationMax},
                           {"twist_collapse", &Row::twistCollapse},
                           {"stitching_residual", &Row::stitchingResidual},
                           {"self_intersecting_faces", &Row::selfIntersectingFaces}};
const Column kTimings[] = {{"deform_ms", &Row::deformMs}, {"bind_ms", &Row::bindMs}};

std::string csvOf(const std::vector<Row>& rows, bool timings) {
  std::ostringstream out;
  out << "character,vertices,faces,handles,solver,deformer,pose_set,pose,bone,twist_degrees,bend_degrees";
  for (const auto& m : kMetrics)
    if (!timings) out << ',' << m.name;
  for (const auto& m : kTimings)
    if (timings) out << ',' << m.name;
  out << '\n';
  for (const Row& r : rows) {
    out << quoted(r.character) << ',' << r.vertices << ',' << r.faces << ',' << quoted(r.handles) << ','
        << quoted(r.solver) << ',' << quoted(r.deformer) << ',' << r.poseSet << ',' << quoted(r.pose) << ',' << r.bone
        << ',' << number(r.twistDegrees) << ',' << number(r.bendDegrees);
    for (const auto& m : kMetrics)
      if (!timings) out << ',' << number(r.*(m.field));
    for (const auto& m : kTimings)
      if (timings) out << ',' << number(r.*(m.field));
    out << '\n';
  }
  return out.str();
}

}  // namespace

std::string toCsv(const std::vector<Row>& rows) { return csvOf(rows, false); }
std::string timingsCsv(const std::vector<Row>& rows) { return csvOf(rows, true); }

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
    out << "  {\"character\": " << str(r.character) << ", \"vertices\": " << r.vertices << ", \"faces\": " << r.faces
        << ", \"handles\": " << str(r.handles) << ", \"solver\": " << str(r.solver)
        << ", \"deformer\": " << str(r.deformer) << ", \"pose_set\": " << str(r.poseSet)
        << ", \"pose\": " << str(r.pose) << ", \"bone\": " << r.bone << ", \"twist_degrees\": " << num(r.twistDegrees)
        << ", \"bend_degrees\": " << num(r.bendDegrees);
    for (const auto& m : kMetrics) out << ", \"" << m.name << "\": " << num(r.*(m.field));
    for (const auto& m : kTimings) out << ", \"" << m.name << "\": " << num(r.*(m.field));
    out << (i + 1 < rows.size() ? "},\n" : "}\n");
  }
  out << "]\n";
  return out.str();
}

std::string summaryTable(const std::vector<Row>& rows) {
  // Cells in first-appearance order.
  // The deformer names a cell's method when every row has the same handles
  // and solver; otherwise the method column says them too.
  bool sameWeights = true;
  for (const Row& r : rows)
    sameWeights = sameWeights && r.handles == rows.front().handles && r.solver == rows.front().solver;
  auto methodOf = [&](const Row& r) {
    if (sameWeights) return r.deformer;
    return r.deformer + " with " + (r.handles == "-" ? "" : r.handles + " handles, ") + r.solver + " weights";
  };
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Row*>> cells;
  for (const Row& r : rows) {
    const std::string key = r.character + " | " + methodOf(r) + " | " + r.poseSet;
    if (!cells.count(key)) order.push_back(key);
    cells[key].push_back(&r);
  }
  std::ostringstream out;
  out << "| character | " << (sameWeights ? "deformer" : "method")
      << " | poses | n | RMS to truth % (mean / max) | volume ratio (min) | self-intersecting "
         "poses | area change p95 (max) | edge distortion p95 (max) | twist collapse (min) | deform ms (mean) |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|\n";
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
    // The pose of the smallest volume, and how many poses pass through themselves.
    const Row* smallestVolume = nullptr;
    int intersecting = 0, counted = 0;
    for (const Row* r : rs) {
      if (!std::isnan(r->volumeRatio) && (!smallestVolume || r->volumeRatio < smallestVolume->volumeRatio))
        smallestVolume = r;
      if (std::isnan(r->selfIntersectingFaces)) continue;
      ++counted;
      if (r->selfIntersectingFaces > 0) ++intersecting;
    }
    std::string volumeText = show(volume.second);
    if (smallestVolume && smallestVolume->selfIntersectingFaces > 0) volumeText += " (self-intersecting)";
    const std::string intersectingText =
        counted ? std::to_string(intersecting) + " of " + std::to_string(counted) : std::string("–");
    out << "| " << first.character << " | " << methodOf(first) << " | " << first.poseSet << " | " << rs.size() << " | "
        << show(rms.first) << " / " << show(rms.second) << " | " << volumeText << " | " << intersectingText << " | "
        << show(area.first) << " (" << show(areaMax.second) << ") | " << show(edge.first) << " ("
        << show(edgeMax.second) << ") | " << show(twist.second) << " | " << show(ms.first) << " |\n";
  }
  return out.str();
}

}  // namespace skinning::evaluation
