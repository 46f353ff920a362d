#include "heat_weight_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "occlusion.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/geometry/polyharmonic.h"
#include "skinning/geometry/sparse_cholesky.h"
#include "skinning/geometry/weight_problem.h"

namespace skinning::plugins {
namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Bones within this fraction of the bounding-box diagonal of the nearest one
// are tied with it (the parent and the child at a joint are equally near).
constexpr double kTieTolerance = 1e-9;
// Smallest distance used in H = c / d^2, as a fraction of the diagonal.
constexpr double kDistanceFloor = 1e-6;
// The step that moves a visibility segment off the vertex's own triangles.
constexpr double kVisibilityStep = 1e-6;

// The mesh without its degenerate triangles, and its components.
struct Surface {
  std::vector<bool> degenerate;  // #F
  int degenerateCount = 0;
  Eigen::MatrixXi F;  // kept triangles
  Components components;
  Eigen::VectorXd area;  // #V lumped (barycentric) area: a third of each kept incident triangle
};

Surface surfaceOf(const Mesh& mesh) {
  Surface s;
  s.degenerate = degenerateTriangles(mesh.V, mesh.F);
  s.degenerateCount = static_cast<int>(std::count(s.degenerate.begin(), s.degenerate.end(), true));
  s.F.resize(mesh.faceCount() - s.degenerateCount, 3);
  for (Eigen::Index f = 0, row = 0; f < mesh.faceCount(); ++f)
    if (!s.degenerate[f]) s.F.row(row++) = mesh.F.row(f);
  Mesh kept{mesh.V, s.F};
  s.components = connectedComponents(kept);
  s.area = lumpedVertexAreas(mesh.V, s.F);
  return s;
}

// The point of the segment [a, b] closest to p (exactly a or b when clamped).
Eigen::Vector3d closestOnSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = (p - a).dot(ab) / ab.squaredNorm();
  if (!(t > 0)) return a;
  if (t >= 1) return b;
  return a + t * ab;
}

// Per vertex: the nearest bones (tied ones together) and their distance, in
// compressed rows (bones[start[v] .. start[v + 1])).
struct NearestBones {
  std::vector<int> start{0};
  std::vector<int> bones;
  std::vector<double> distance;  // infinity: none
  void add(const std::vector<int>& tied, double d) {
    bones.insert(bones.end(), tied.begin(), tied.end());
    start.push_back(static_cast<int>(bones.size()));
    distance.push_back(tied.empty() ? std::numeric_limits<double>::infinity() : d);
  }
  bool empty(int v) const { return start[v] == start[v + 1]; }
};

}  // namespace

HeatWeightSolver::HeatWeightSolver(HeatOptions options) : options_(options) {
  if (!std::isfinite(options_.heatConstant) || !(options_.heatConstant > 0))
    throw Error("heat weights: heat-constant must be finite and positive");
  if (options_.maxInfluences < 0) throw Error("heat weights: max-influences must be 0 (all) or positive");
}

Eigen::MatrixXd HeatWeightSolver::solve(const Character& character, const Eigen::VectorXi& handles,
                                        const ProgressCallback& progress) {
  const auto start = Clock::now();
  auto stage = [&](double fraction, const char* name) {
    if (progress && !progress(fraction, name)) throw Cancelled();
  };
  report_ = HeatReport{};
  HeatReport r;
  const Mesh& mesh = character.mesh;
  const Skeleton& skeleton = character.skeleton;
  const Eigen::Index n = mesh.vertexCount();
  const int K = skeleton.boneCount();
  checkWeightProblem(mesh, handles, K, "heat weights", /*requireHandles=*/false);
  r.vertices = static_cast<int>(n);
  r.bones = K;

  // ---- nearest bones, visible and not -------------------------------------------------
  stage(0.0, "visibility");
  auto t = Clock::now();
  const Surface surface = surfaceOf(mesh);
  r.degenerateFaces = surface.degenerateCount;
  r.components = surface.components.count;
  const double diagonal = std::max(boundingBoxDiagonal(mesh.V), std::numeric_limits<double>::min());
  const double tie = kTieTolerance * diagonal, step = kVisibilityStep * diagonal;
  const Eigen::MatrixXd normals = vertexNormals(mesh.V, surface.F);
  std::optional<TriangleOcclusion> occlusion;
  if (options_.visibility) occlusion.emplace(mesh.V, surface.F, std::vector<bool>{});

  auto visible = [&](const Eigen::Vector3d& v, const Eigen::Vector3d& n, const Eigen::Vector3d& q) {
    const Eigen::Vector3d d = q - v;
    const double length = d.norm();
    if (length <= 2 * step) return true;  // the vertex is on the bone
    const Eigen::Vector3d u = d / length;
    // Off the vertex's own triangles: a step along the segment, and a step to the
    // side of the surface the segment leaves to (inside when it heads inwards).
    const Eigen::Vector3d side = u.dot(n) > 0 ? n : Eigen::Vector3d(-n);
    ++r.visibilityQueries;
    return !occlusion->blocked(v + step * (u + side), q + step * (side - u));
  };

  NearestBones nearest, nearestVisible;
  std::vector<double> distance(static_cast<std::size_t>(K));
  std::vector<Eigen::Vector3d> closest(static_cast<std::size_t>(K));
  std::vector<int> order(static_cast<std::size_t>(K)), tied, tiedVisible;
  const Eigen::Index reportEvery = std::max<Eigen::Index>(256, n / 50);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i % reportEvery == 0) stage(0.4 * double(i) / double(n), "visibility");
    tied.clear();
    tiedVisible.clear();
    if (handles(i) >= 0) {  // fixed: no heat needed
      nearest.add(tied, 0.0);
      nearestVisible.add(tied, 0.0);
      continue;
    }
    const Eigen::Vector3d v = mesh.V.row(i).transpose();
    for (int k = 0; k < K; ++k) {
      closest[k] = closestOnSegment(v, skeleton.heads().row(k).transpose(), skeleton.tails().row(k).transpose());
      distance[k] = (closest[k] - v).norm();
    }
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return distance[a] < distance[b]; });
    for (int k : order) {
      if (distance[k] > distance[order[0]] + tie) break;
      tied.push_back(k);
    }
    nearest.add(tied, distance[order[0]]);
    if (!occlusion) {
      nearestVisible.add(tied, distance[order[0]]);
      continue;
    }
    // By increasing distance: the first visible bone, then the visible ones tied with it.
    const Eigen::Vector3d normal = normals.row(i).transpose();
    double first = std::numeric_limits<double>::infinity();
    for (int k : order) {
      if (distance[k] > first + tie) break;
      if (visible(v, normal, closest[k])) {
        if (tiedVisible.empty()) first = distance[k];
        tiedVisible.push_back(k);
      }
    }
    nearestVisible.add(tiedVisible, first);
    if (tiedVisible.empty()) ++r.verticesWithoutVisibleBone;
  }

  // Classify: fixed (handles), isolated (no area: row = p), free (solved). A
  // component where no free vertex sees a bone uses the nearest bones instead.
  std::vector<char> componentSees(static_cast<std::size_t>(surface.components.count), 0);
  std::vector<int> componentFree(static_cast<std::size_t>(surface.components.count), 0);
  Eigen::VectorXi freeIndex = Eigen::VectorXi::Constant(n, -1), fixedIndex = Eigen::VectorXi::Constant(n, -1);
  std::vector<int> freeVertices, fixedBone, isolated;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (handles(i) >= 0) {
      fixedIndex(i) = static_cast<int>(fixedBone.size());
      fixedBone.push_back(handles(i));
    } else if (!(surface.area(i) > 0)) {
      isolated.push_back(static_cast<int>(i));
    } else {
      freeIndex(i) = static_cast<int>(freeVertices.size());
      freeVertices.push_back(static_cast<int>(i));
      const int c = surface.components.label(i);
      ++componentFree[c];
      if (!nearestVisible.empty(static_cast<int>(i))) componentSees[c] = 1;
    }
  }
  for (int c = 0; c < surface.components.count; ++c)
    if (componentFree[c] > 0 && !componentSees[c]) {
      ++r.invisibleComponents;
      r.invisibleComponentVertices += componentFree[c];
      r.invisibleComponentLabels.push_back(c);
    }
  // The source of vertex i's heat: its visible bones, or its nearest ones.
  auto sourceOf = [&](int i) -> const NearestBones& {
    if (freeIndex(i) >= 0 && componentSees[surface.components.label(i)]) return nearestVisible;
    if (freeIndex(i) < 0 && !nearestVisible.empty(i)) return nearestVisible;  // isolated vertex that sees a bone
    return nearest;
  };
  r.visibilityMs = millisecondsSince(t);

  // ---- the system (-L + M H) on the free vertices --------------------------------------
  stage(0.4, "Laplacian");
  t = Clock::now();
  LaplacianBlocks blocks = cotangentLaplacianBlocks(mesh.V, mesh.F, freeIndex, fixedIndex);
  const int freeCount = static_cast<int>(freeVertices.size());
  const double c = options_.heatConstant, floor = kDistanceFloor * diagonal;
  Eigen::VectorXd massHeat = Eigen::VectorXd::Zero(freeCount);  // M_ii H_ii
  for (int f = 0; f < freeCount; ++f) {
    const int i = freeVertices[f];
    const NearestBones& source = sourceOf(i);
    if (source.empty(i)) continue;
    const double d = std::max(source.distance[i], floor);
    massHeat(f) = surface.area(i) * c / (d * d);
  }
  {
    Eigen::SparseMatrix<double> D(freeCount, freeCount);
    D.reserve(Eigen::VectorXi::Constant(freeCount, 1));
    for (int f = 0; f < freeCount; ++f) D.insert(f, f) = massHeat(f);
    blocks.Aff += D;
  }
  r.laplacianMs = millisecondsSince(t);

  stage(0.5, "factorization");
  t = Clock::now();
  SparseCholesky cholesky;
  if (freeCount > 0)
    cholesky.factor(blocks.Aff, "heat weights: -L + M H on the " + std::to_string(freeCount) + " free vertices");
  r.factorMs = millisecondsSince(t);

  // Right-hand sides M H p_k - A_fc W_c (W_c the one-hot rows of the handles).
  stage(0.8, "solve");
  t = Clock::now();
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(freeCount, K);
  for (int f = 0; f < freeCount; ++f) {
    const int i = freeVertices[f];
    const NearestBones& source = sourceOf(i);
    const int first = source.start[i], count = source.start[i + 1] - first;
    for (int j = 0; j < count; ++j) X(f, source.bones[first + j]) += massHeat(f) / count;
  }
  for (Eigen::Index col = 0; col < blocks.Afc.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(blocks.Afc, col); it; ++it)
      X(it.row(), fixedBone[col]) -= it.value();
  if (freeCount > 0) cholesky.solveInPlace(X);
  r.solveMs = millisecondsSince(t);
  if (!X.allFinite()) throw Error("heat weights: the solve produced non-finite weights");

  // ---- the contract ---------------------------------------------------------------------
  stage(0.9, "assembling weights");
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(isolated.size()), K);
  for (std::size_t j = 0; j < isolated.size(); ++j) {
    const int i = isolated[j];
    const NearestBones& source = sourceOf(i);
    const int first = source.start[i], count = source.start[i + 1] - first;
    for (int b = 0; b < count; ++b) P(static_cast<Eigen::Index>(j), source.bones[first + b]) = 1.0 / count;
  }
  r.unityErrorBeforeNormalization = partitionOfUnityError(X);
  r.largestClampingViolation = clampAndRenormalize(X);
  clampAndRenormalize(P);
  keepLargestInfluences(X, options_.maxInfluences);
  keepLargestInfluences(P, options_.maxInfluences);
  r.unityErrorAfterNormalization = std::max(partitionOfUnityError(X), partitionOfUnityError(P));

  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, K);
  for (Eigen::Index i = 0; i < n; ++i)
    if (handles(i) >= 0) W(i, handles(i)) = 1.0;
  for (int f = 0; f < freeCount; ++f) W.row(freeVertices[f]) = X.row(f);
  for (std::size_t j = 0; j < isolated.size(); ++j) W.row(isolated[j]) = P.row(static_cast<Eigen::Index>(j));

  if (r.invisibleComponents > 0)
    warn("heat weights: " + std::to_string(r.invisibleComponents) + " of " + std::to_string(r.components) +
         " connected components (" + std::to_string(r.invisibleComponentVertices) +
         " vertices) see no bone; each is heated by its nearest bones regardless of visibility");
  if (!isolated.empty())
    warn("heat weights: " + std::to_string(isolated.size()) +
         " vertices lie in no non-degenerate triangle; each takes its nearest (visible) bone");
  if (r.degenerateFaces > 0)
    warn("heat weights: skipped " + std::to_string(r.degenerateFaces) + " degenerate (zero-area) triangles");
  stage(1.0, "done");

  r.freeVertices = freeCount;
  r.handleVertices = static_cast<int>(fixedBone.size());
  r.isolatedVertices = static_cast<int>(isolated.size());
  r.totalMs = millisecondsSince(start);
  report_ = r;
  return W;
}

Statistics HeatWeightSolver::statistics() const {
  const HeatReport& r = report_;
  return {{"vertices", double(r.vertices)},
          {"bones", double(r.bones)},
          {"free vertices", double(r.freeVertices)},
          {"handle vertices", double(r.handleVertices)},
          {"isolated vertices", double(r.isolatedVertices)},
          {"connected components", double(r.components)},
          {"vertices without a visible bone", double(r.verticesWithoutVisibleBone)},
          {"components without a visible bone", double(r.invisibleComponents)},
          {"vertices of components without a visible bone", double(r.invisibleComponentVertices)},
          {"degenerate faces", double(r.degenerateFaces)},
          {"visibility queries", double(r.visibilityQueries)},
          {"partition of unity error before normalization", r.unityErrorBeforeNormalization},
          {"largest clamping violation", r.largestClampingViolation},
          {"partition of unity error after normalization", r.unityErrorAfterNormalization},
          {"visibility ms", r.visibilityMs},
          {"laplacian ms", r.laplacianMs},
          {"factor ms", r.factorMs},
          {"solve ms", r.solveMs},
          {"total ms", r.totalMs}};
}

WeightSolverInfo HeatWeightSolver::info() {
  WeightSolverInfo info;
  info.name = "heat";
  info.description =
      "Bone heat (Baran & Popovic 2007, Blender's automatic weights): (-L + M H) w = M H p, heat from the "
      "nearest visible bone; handle vertices, when given, are Dirichlet constraints";
  info.parameters = {
      ParameterSpec::number("heat-constant", 1.0, 0.01, 100.0,
                            "c in H = c / d^2: larger keeps weights closer to the nearest bone (paper: 1)"),
      ParameterSpec::flag("visibility", true,
                          "Only bones seen from the vertex (segment not crossing the mesh) heat it; off: all bones"),
      ParameterSpec::integer("max-influences", 0, 0, 64,
                             "Keep only the N largest weights per vertex and renormalize; 0 keeps all")};
  info.create = [](const ParameterSet& p) {
    HeatOptions options;
    options.heatConstant = p.number("heat-constant");
    options.visibility = p.flag("visibility");
    options.maxInfluences = static_cast<int>(p.integer("max-influences"));
    return std::make_unique<HeatWeightSolver>(options);
  };
  return info;
}

}  // namespace skinning::plugins
