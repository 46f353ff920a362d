#pragma once
// Triangle meshes at the algorithm level: libigl-style Eigen matrices.
//
//   V  #V x 3  vertex positions (double), row i is the i-th `v` line of the OBJ file
//   F  #F x 3  vertex indices of the triangles (0-based, counter-clockwise)
//
// OpenMesh is used at the boundary (reading, topology validation); see
// mesh_openmesh.h for the conversion.
#include <Eigen/Core>

namespace skinning {

// Vertex positions in single precision, #V x 3, row-major: x y z of a vertex
// together, the layout of a C-order float32 .npy frame and of a numpy (#V, 3)
// float32 array, so either can be filled in place (Deformer::deformFloat).
using PositionsF = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Mesh {
  Eigen::MatrixXd V;
  Eigen::MatrixXi F;

  Eigen::Index vertexCount() const { return V.rows(); }
  Eigen::Index faceCount() const { return F.rows(); }
};

// Connected components over the faces (a vertex in no face is a component of its own).
struct Components {
  Eigen::VectorXi label;  // #V, component index of each vertex, 0..count-1
  int count = 0;
};
Components connectedComponents(const Mesh& mesh);

// Twice the area of each triangle, #F x 1.
Eigen::VectorXd doubleAreas(const Mesh& mesh);

// Unit area-weighted vertex normals, #V x 3 (zero rows for vertices in no face).
Eigen::MatrixXd vertexNormals(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

// Length of the bounding-box diagonal of V (0 for an empty mesh).
double boundingBoxDiagonal(const Eigen::MatrixXd& V);

// V = D with each coordinate rounded to the nearest float. D #V x 3; V must
// already be D.rows() x 3 (a view of a host's buffer): otherwise an Error naming
// `who`, and V is left as it was.
void roundPositions(const Eigen::MatrixXd& D, Eigen::Ref<PositionsF> V, const char* who);

}  // namespace skinning
