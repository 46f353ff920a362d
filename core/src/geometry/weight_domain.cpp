#include "skinning/geometry/weight_domain.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "skinning/character.h"
#include "skinning/error.h"
#include "skinning/geometry/laplacian.h"
#include "skinning/geometry/polyharmonic.h"
#include "skinning/geometry/tet_laplacian.h"
#include "skinning/geometry/tetrahedralize.h"
#include "skinning/metrics.h"
#include "skinning/self_intersections.h"
#include "skinning/skeleton.h"

namespace skinning {
namespace {

// The generalized winding number of the closed triangles F around p (van
// Oosterom & Strackee's solid angle per triangle, summed, over 4 pi): +-1
// inside, 0 outside.
double windingNumber(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::RowVector3d& p) {
  double total = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d a = V.row(F(f, 0)) - p, b = V.row(F(f, 1)) - p, c = V.row(F(f, 2)) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * M_PI);
}

double meanEdgeLength(const Mesh& mesh) {
  double sum = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) sum += (mesh.V.row(mesh.F(f, k)) - mesh.V.row(mesh.F(f, (k + 1) % 3))).norm();
  return mesh.F.rows() ? sum / double(3 * mesh.F.rows()) : 0.0;
}

// Points along each bone at (i + 1/2) / n of its length, n = ceil(length / spacing)
// (at least 2): the ends are left out, so a joint belongs to neither bone.
void sampleBones(const Skeleton& skeleton, double spacing, Eigen::MatrixXd& points, std::vector<int>& bone) {
  std::vector<Eigen::RowVector3d> list;
  bone.clear();
  for (int k = 0; k < skeleton.boneCount(); ++k) {
    const Eigen::RowVector3d head = skeleton.heads().row(k), tail = skeleton.tails().row(k);
    const double length = (tail - head).norm();
    if (!(length > 0)) continue;
    const int n = std::max(2, static_cast<int>(std::ceil(length / spacing)));
    for (int i = 0; i < n; ++i) {
      list.push_back(head + (tail - head) * ((i + 0.5) / n));
      bone.push_back(k);
    }
  }
  points.resize(static_cast<Eigen::Index>(list.size()), 3);
  for (std::size_t i = 0; i < list.size(); ++i) points.row(static_cast<Eigen::Index>(i)) = list[i];
}

void addTetFaces(const Eigen::MatrixXi& T, std::vector<Eigen::RowVector3i>& faces) {
  for (Eigen::Index t = 0; t < T.rows(); ++t) {
    faces.emplace_back(T(t, 0), T(t, 1), T(t, 2));
    faces.emplace_back(T(t, 0), T(t, 1), T(t, 3));
    faces.emplace_back(T(t, 0), T(t, 2), T(t, 3));
    faces.emplace_back(T(t, 1), T(t, 2), T(t, 3));
  }
}

}  // namespace

WeightDomain surfaceWeightDomain(const Mesh& mesh, const Eigen::VectorXi& handles) {
  WeightDomain d;
  d.mesh = mesh;
  d.handles = handles;
  d.L = cotangentLaplacian(mesh.V, mesh.F, &d.report.degenerateElements);
  d.mass = lumpedVertexAreas(mesh.V, mesh.F);
  d.surfaceVertexCount = mesh.vertexCount();
  d.report.domainVertices = static_cast<int>(mesh.vertexCount());
  return d;
}

WeightDomain volumeWeightDomain(const Mesh& mesh, const Skeleton& skeleton, const Eigen::VectorXi& handles,
                                const VolumeDomainOptions& options, const std::string& who,
                                const std::function<bool()>& keepGoing) {
  if (!options.volume) return surfaceWeightDomain(mesh, handles);
  if (!(options.tetSize >= 0) || !(options.sampleSpacing >= 0))
    throw Error(who + ": tet-size and the bone sample spacing must be >= 0");
  const auto start = std::chrono::steady_clock::now();
  WeightDomainReport r;
  r.volume = true;
  const Eigen::Index n = mesh.vertexCount();
  const Components components = connectedComponents(mesh);
  r.components = components.count;
  std::vector<std::vector<int>> facesOf(static_cast<std::size_t>(components.count));
  for (Eigen::Index f = 0; f < mesh.faceCount(); ++f) facesOf[components.label(mesh.F(f, 0))].push_back(int(f));

  const double diagonal = boundingBoxDiagonal(mesh.V);
  const double spacing = options.sampleSpacing > 0 ? options.sampleSpacing
                         : options.tetSize > 0     ? std::min(meanEdgeLength(mesh), options.tetSize * diagonal)
                                                   : meanEdgeLength(mesh);
  Eigen::MatrixXd samples;
  std::vector<int> sampleBone;
  sampleBones(skeleton, spacing > 0 ? spacing : diagonal / 20, samples, sampleBone);
  TetrahedralizeOptions tetOptions;
  if (options.tetSize > 0) {
    const double edge = options.tetSize * diagonal;
    tetOptions.maxTetVolume = edge * edge * edge / (6.0 * std::sqrt(2.0));
  }

  std::vector<Eigen::RowVector3d> extraVertices;  // after the #V surface vertices
  std::vector<int> extraHandles;
  std::vector<Eigen::RowVector3i> connectivity;
  std::vector<Eigen::Vector4i> tets;
  std::vector<Eigen::RowVector3i> surfaceTriangles;  // of the components solved on the surface
  std::vector<char> boneInside(static_cast<std::size_t>(skeleton.boneCount()), 0);
  std::vector<int> open, intersecting, rejected;

  for (int c = 0; c < components.count; ++c) {
    const std::vector<int>& faces = facesOf[static_cast<std::size_t>(c)];
    if (faces.empty()) continue;  // an isolated vertex: takes the nearest row
    // The component on its own vertices.
    std::vector<int> vertices, local(static_cast<std::size_t>(n), -1);
    Eigen::MatrixXi F(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t i = 0; i < faces.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.F(faces[i], k);
        if (local[v] < 0) local[v] = static_cast<int>(vertices.size()), vertices.push_back(v);
        F(static_cast<Eigen::Index>(i), k) = local[v];
      }
    Eigen::MatrixXd V(static_cast<Eigen::Index>(vertices.size()), 3);
    for (std::size_t i = 0; i < vertices.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = mesh.V.row(vertices[i]);

    auto solveOnSurface = [&](std::vector<int>& kind) {
      kind.push_back(c);
      r.surfaceSolvedVertices += static_cast<int>(vertices.size());
      for (int f : faces) surfaceTriangles.emplace_back(mesh.F.row(f));
    };
    if (!isClosedSurface(F)) {
      solveOnSurface(open);
      continue;
    }
    if (selfIntersectingFaces(V, F) > 0) {
      solveOnSurface(intersecting);
      continue;
    }
    // The bone samples inside, away from its vertices (TetGen would merge them).
    const Eigen::RowVector3d low = V.colwise().minCoeff(), high = V.colwise().maxCoeff();
    const double tooClose = 1e-6 * diagonal;
    std::vector<int> inside;
    for (Eigen::Index s = 0; s < samples.rows(); ++s) {
      const Eigen::RowVector3d p = samples.row(s);
      if ((p.array() < low.array()).any() || (p.array() > high.array()).any()) continue;
      if (std::abs(windingNumber(V, F, p)) < 0.5) continue;
      if ((V.rowwise() - p).rowwise().norm().minCoeff() <= tooClose) continue;
      inside.push_back(static_cast<int>(s));
    }
    Eigen::MatrixXd points(static_cast<Eigen::Index>(inside.size()), 3);
    for (std::size_t i = 0; i < inside.size(); ++i) points.row(static_cast<Eigen::Index>(i)) = samples.row(inside[i]);
    TetMesh solid;
    try {
      solid = tetrahedralizeSurface(V, F, points, tetOptions, keepGoing);
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      if (std::string(e.what()).find("cannot run") != std::string::npos) throw;
      warn(who + ": component " + std::to_string(c) + " (" + std::to_string(vertices.size()) +
           " vertices) could not be tetrahedralized, solved on the surface: " + e.what());
      solveOnSurface(rejected);
      continue;
    }
    // Local vertex i -> domain vertex: the surface's own, then new ones.
    std::vector<int> global(static_cast<std::size_t>(solid.V.rows()));
    for (std::size_t i = 0; i < vertices.size(); ++i) global[i] = vertices[i];
    for (Eigen::Index i = static_cast<Eigen::Index>(vertices.size()); i < solid.V.rows(); ++i) {
      global[static_cast<std::size_t>(i)] = static_cast<int>(n + static_cast<Eigen::Index>(extraVertices.size()));
      extraVertices.push_back(solid.V.row(i));
      const Eigen::Index sample = i - static_cast<Eigen::Index>(vertices.size());
      const int bone = sample < points.rows() ? sampleBone[static_cast<std::size_t>(inside[sample])] : -1;
      extraHandles.push_back(bone);
      if (bone >= 0)
        boneInside[static_cast<std::size_t>(bone)] = 1, ++r.boneSamples;
      else
        ++r.interiorVertices;
    }
    for (Eigen::Index t = 0; t < solid.T.rows(); ++t)
      tets.emplace_back(global[solid.T(t, 0)], global[solid.T(t, 1)], global[solid.T(t, 2)], global[solid.T(t, 3)]);
    ++r.solidComponents;
  }

  WeightDomain d;
  d.surfaceVertexCount = n;
  const Eigen::Index total = n + static_cast<Eigen::Index>(extraVertices.size());
  d.mesh.V.resize(total, 3);
  d.mesh.V.topRows(n) = mesh.V;
  d.handles.resize(total);
  d.handles.head(n) = handles;
  for (std::size_t i = 0; i < extraVertices.size(); ++i) {
    d.mesh.V.row(n + static_cast<Eigen::Index>(i)) = extraVertices[i];
    d.handles(n + static_cast<Eigen::Index>(i)) = extraHandles[i];
  }
  Eigen::MatrixXi T(static_cast<Eigen::Index>(tets.size()), 4),
      S(static_cast<Eigen::Index>(surfaceTriangles.size()), 3);
  for (std::size_t t = 0; t < tets.size(); ++t) T.row(static_cast<Eigen::Index>(t)) = tets[t].transpose();
  for (std::size_t f = 0; f < surfaceTriangles.size(); ++f) S.row(static_cast<Eigen::Index>(f)) = surfaceTriangles[f];
  addTetFaces(T, connectivity);
  d.mesh.F.resize(static_cast<Eigen::Index>(connectivity.size()) + S.rows(), 3);
  for (std::size_t f = 0; f < connectivity.size(); ++f) d.mesh.F.row(static_cast<Eigen::Index>(f)) = connectivity[f];
  d.mesh.F.bottomRows(S.rows()) = S;
  int degenerateTets = 0, degenerateTriangles = 0;
  d.L = tetCotangentLaplacian(d.mesh.V, T, &degenerateTets);
  d.mass = lumpedVertexVolumes(d.mesh.V, T);
  if (S.rows() > 0) {
    d.L += cotangentLaplacian(d.mesh.V, S, &degenerateTriangles);
    d.mass += lumpedVertexAreas(d.mesh.V, S);
  }
  r.degenerateElements = degenerateTets + degenerateTriangles;
  if (r.degenerateElements > 0)
    warn(who + ": skipped " + std::to_string(degenerateTets) + " degenerate tetrahedra and " +
         std::to_string(degenerateTriangles) + " degenerate triangles");
  r.tetrahedra = static_cast<int>(T.rows());
  r.domainVertices = static_cast<int>(total);
  r.openComponents = static_cast<int>(open.size());
  r.selfIntersectingComponents = static_cast<int>(intersecting.size());
  r.rejectedComponents = static_cast<int>(rejected.size());
  r.bonesOutside = static_cast<int>(std::count(boneInside.begin(), boneInside.end(), 0));
  r.meshMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  auto listed = [](const std::vector<int>& list) {
    std::string text;
    for (std::size_t i = 0; i < std::min<std::size_t>(list.size(), 10); ++i)
      text += (i ? ", " : "") + std::to_string(list[i]);
    return text + (list.size() > 10 ? ", ..." : "");
  };
  if (!open.empty() || !intersecting.empty())
    warn(who + ": " + std::to_string(open.size()) + " open and " + std::to_string(intersecting.size()) +
         " self-intersecting of " + std::to_string(r.components) + " components (" +
         std::to_string(r.surfaceSolvedVertices) +
         " vertices with the rejected ones) cannot be filled: solved on "
         "the surface with their handle vertices, or given the nearest solved row without any (components " +
         listed(open.empty() ? intersecting : open) + ")");
  if (r.bonesOutside > 0) {
    std::vector<int> outside;
    for (int k = 0; k < skeleton.boneCount(); ++k)
      if (!boneInside[static_cast<std::size_t>(k)]) outside.push_back(k);
    warn(who + ": " + std::to_string(outside.size()) + " bones lie outside every filled component (bones " +
         listed(outside) + "); they are fixed only at their handle vertices");
  }
  d.report = r;
  return d;
}

Eigen::MatrixXd PolyharmonicProblem::surfaceWeights(const Eigen::MatrixXd& X, int boneCount) const {
  return assembleWeights(domain.mesh, split, X, boneCount).topRows(domain.surfaceVertexCount);
}

void PolyharmonicProblem::warn(int boneCount, const std::string& who) const {
  warnAboutSplit(split, domain.handles, boneCount, domain.report.volume ? 0 : domain.report.degenerateElements, who);
}

PolyharmonicProblem polyharmonicProblem(const Character& character, const Eigen::VectorXi& handles,
                                        const VolumeDomainOptions& options, int order, const std::string& who,
                                        const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  const int K = character.skeleton.boneCount();
  checkWeightProblem(character.mesh, handles, K, who, !options.volume);
  PolyharmonicProblem p;
  p.domain = volumeWeightDomain(character.mesh, character.skeleton, handles, options, who,
                                [&] { return !progress || progress(0.0, "tetrahedral mesh"); });
  if ((p.domain.handles.array() < 0).all())
    throw Error(who + ": no handle vertices and no bone inside a closed component");
  p.split = splitByHandles(p.domain.mesh, p.domain.handles);
  splitBlocks(polyharmonicMatrix(p.domain.L, p.domain.mass, order), p.split.freeIndex, p.split.fixedIndex, p.Qff,
              p.Qfc);
  p.matrixMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return p;
}

std::vector<ParameterSpec> weightDomainParameters() {
  return {ParameterSpec::choice("domain", "surface", {"surface", "volume"},
                                "surface: the triangles, handles fixed; volume: each closed component filled with "
                                "tetrahedra (TetGen), points along the bones fixed too (as in the papers)"),
          ParameterSpec::number("tet-size", 0.0, 0.0, 0.5,
                                "domain=volume: the largest tetrahedron's edge as a fraction of the bounding box "
                                "diagonal; 0 leaves the size to TetGen's quality bound (coarsest)")};
}

VolumeDomainOptions weightDomainOptions(const ParameterSet& parameters) {
  VolumeDomainOptions o;
  o.volume = parameters.text("domain") == "volume";
  o.tetSize = parameters.number("tet-size");
  return o;
}

void appendDomainStatistics(const WeightDomainReport& r, Statistics& statistics) {
  if (!r.volume) return;
  const Statistics more = {{"solid components", double(r.solidComponents)},
                           {"open components", double(r.openComponents)},
                           {"self-intersecting components", double(r.selfIntersectingComponents)},
                           {"components TetGen rejected", double(r.rejectedComponents)},
                           {"surface-solved vertices", double(r.surfaceSolvedVertices)},
                           {"tetrahedra", double(r.tetrahedra)},
                           {"domain vertices", double(r.domainVertices)},
                           {"interior vertices", double(r.interiorVertices)},
                           {"bone samples", double(r.boneSamples)},
                           {"bones outside the solids", double(r.bonesOutside)},
                           {"meshing ms", r.meshMs}};
  statistics.insert(statistics.end(), more.begin(), more.end());
}

}  // namespace skinning
