#pragma once
// Where the Laplacian-type weight solvers (`harmonic`, `biharmonic`, `bbw`)
// solve: on the surface (the triangles, the given handle vertices fixed), or
// in the volume as the papers do (Jacobson et al. 2011, section 4): every
// closed component of the character is filled with tetrahedra (TetGen,
// tetrahedralize.h, which keeps the surface vertices), points sampled along
// each bone inside it become vertices fixed to 1 for their bone, and the
// surface takes the weights of its own vertices, read off directly.
//
// The solver sees one "domain": a vertex set whose first #V vertices are the
// surface's, a Laplacian L and lumped mass on it, the handles of all its
// vertices, and a Mesh whose faces give its connectivity (for the components
// of weight_problem.h). The domain's blocks are independent: tetrahedra of
// each closed component (tet_laplacian.h), and the triangles of the
// components that cannot be filled (open, self-intersecting, or rejected by
// TetGen), which are solved on the surface with their handle vertices, or,
// without handle vertices, take the row of the nearest solved vertex
// (assembleWeights). Each such component is counted and warned about.
//
// Shapes: surface V #V x 3, F #F x 3, handles #V (bone or -1); the domain has
// #D >= #V vertices.
#include <string>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "skinning/geometry/weight_problem.h"
#include "skinning/mesh.h"
#include "skinning/plugin/interfaces.h"
#include "skinning/plugin/parameters.h"

namespace skinning {

class Skeleton;
struct Character;

struct VolumeDomainOptions {
  bool volume = false;       // false: the surface alone (the solvers' behaviour before volumes)
  double tetSize = 0;        // the largest tetrahedron's edge as a fraction of the bounding box diagonal
                             // (TetGen -a, the regular tetrahedron's volume); 0: TetGen's quality bound alone
  double sampleSpacing = 0;  // distance between bone samples; 0: the mean surface edge length
};

struct WeightDomainReport {
  bool volume = false;
  int components = 0;                  // of the surface, over its faces
  int solidComponents = 0;             // closed and filled with tetrahedra
  int openComponents = 0;              // with a boundary or non-manifold edge: solved on the surface
  int selfIntersectingComponents = 0;  // closed but self-intersecting: solved on the surface
  int rejectedComponents = 0;          // closed, TetGen failed: solved on the surface
  int surfaceSolvedVertices = 0;       // vertices of those three kinds
  int tetrahedra = 0, domainVertices = 0, interiorVertices = 0;  // interior: neither surface nor bone samples
  int boneSamples = 0;                                           // inside a solid component (fixed vertices)
  int bonesOutside = 0;                                          // bones with no sample inside any solid component
  int degenerateElements = 0;                                    // tetrahedra and triangles the Laplacian skipped
  double meshMs = 0;                                             // the tetrahedral meshing (all components)
};

struct WeightDomain {
  Mesh mesh;                      // #D x 3 vertices (the surface's first), faces: connectivity only
  Eigen::VectorXi handles;        // #D: the given handles, each bone sample's bone, -1 elsewhere
  Eigen::SparseMatrix<double> L;  // #D x #D, negative semi-definite, L 1 = 0
  Eigen::VectorXd mass;           // #D lumped areas (surface) and volumes (solids)
  Eigen::Index surfaceVertexCount = 0;
  WeightDomainReport report;
};

// The surface: L the cotangent Laplacian, mass the lumped areas, handles as given.
WeightDomain surfaceWeightDomain(const Mesh& mesh, const Eigen::VectorXi& handles);

// The volume as described above (the surface domain when !options.volume).
// skeleton: the bones whose rest segments are sampled. `who` prefixes the
// warnings (skinning::warn): components solved on the surface, by kind;
// bones outside every solid. keepGoing as for tetrahedralizeSurface. Throws
// Error when the `tetgen` program is missing and a component is closed.
WeightDomain volumeWeightDomain(const Mesh& mesh, const Skeleton& skeleton, const Eigen::VectorXi& handles,
                                const VolumeDomainOptions& options, const std::string& who,
                                const std::function<bool()>& keepGoing = {});

// What harmonic, biharmonic and bbw solve: the domain, its vertices split by
// its handles (weight_problem.h), and the blocks of the order-k matrix Q of
// polyharmonic.h on it: Qff #free x #free, Qfc #free x #fixed.
struct PolyharmonicProblem {
  WeightDomain domain;
  HandleSplit split;
  Eigen::SparseMatrix<double> Qff, Qfc;
  double matrixMs = 0;  // building the domain (with the meshing) and Q
  // The #V surface rows of the solution X (#free x K): assembleWeights on the domain.
  Eigen::MatrixXd surfaceWeights(const Eigen::MatrixXd& X, int boneCount) const;
  // warnAboutSplit for the domain (degenerate elements are warned about when the domain is made).
  void warn(int boneCount, const std::string& who) const;
};

// Checks the input (checkWeightProblem; for the volume the handles may all be
// -1 when a bone lies inside a closed component), builds the domain and Q.
// progress is asked while TetGen runs (false: Cancelled). Throws Error
// prefixed by who.
PolyharmonicProblem polyharmonicProblem(const Character& character, const Eigen::VectorXi& handles,
                                        const VolumeDomainOptions& options, int order, const std::string& who,
                                        const ProgressCallback& progress = {});

// The domain's parameters, shared by the solvers: `domain` (surface | volume)
// and `tet-size` (0 .. 0.5), and the options they give.
std::vector<ParameterSpec> weightDomainParameters();
VolumeDomainOptions weightDomainOptions(const ParameterSet& parameters);
// The report as named statistics ("tetrahedra", "solid components", ...);
// nothing for a surface domain.
void appendDomainStatistics(const WeightDomainReport& report, Statistics& statistics);

}  // namespace skinning
