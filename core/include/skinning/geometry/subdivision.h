#pragma once
// Midpoint (1-to-4) subdivision of a rigged character, to make large test and
// benchmark characters out of the course meshes (a level multiplies the
// vertices by about 4: context-aware's 18,453 become 1.18 million at level 3).
// The surface keeps its shape exactly (new vertices lie on the old triangles),
// so handles, weights and example shapes carry over by interpolation.
//
// Vertex numbering: the mesh's own vertices keep their indices [0, #V); vertex
// #V + e is the midpoint of edge e, edges ordered by (smaller endpoint, larger
// endpoint). Face f = (a, b, c) becomes faces 4f .. 4f+3: (a, ab, ca),
// (ab, b, bc), (ca, bc, c), (ab, bc, ca), with the orientation kept.
#include <Eigen/Core>

#include "skinning/character.h"
#include "skinning/mesh.h"

namespace skinning {

struct Subdivision {
  Mesh mesh;              // #V + #E vertices, 4 #F faces
  Eigen::MatrixXi edges;  // #E x 2: the endpoints of the new vertex #V + e (smaller first)
};

// One level. Input: a triangle mesh (#V x 3, #F x 3, indices in [0, #V)).
// Throws Error for a face index outside the mesh.
Subdivision subdivideMidpoint(const Mesh& mesh);

// Per-vertex data of the subdivided mesh: the rows of `perVertex` (#V x C), then
// for each edge the mean of its endpoints' rows ((#V + #E) x C).
Eigen::MatrixXd interpolateAtMidpoints(const Eigen::MatrixXd& perVertex, const Eigen::MatrixXi& edges);

// Handles (#V, bone or -1) of the subdivided mesh: a midpoint belongs to a bone
// when both endpoints do, else it is free.
Eigen::VectorXi handlesAtMidpoints(const Eigen::VectorXi& handles, const Eigen::MatrixXi& edges);

// `levels` levels of the whole character: the mesh, its example shapes and its
// own weights (if any) are subdivided, the skeleton, animation and clips kept.
// handles (optional, #V of the input) is replaced by the subdivided handles.
// The directory is kept, so the result still finds nothing else on disk: use
// the returned handles, not Character::handlesPath().
Character subdivideCharacter(const Character& character, int levels, Eigen::VectorXi* handles = nullptr);

}  // namespace skinning
