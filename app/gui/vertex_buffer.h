#pragma once
// What a view uploads per frame, computed on the CPU without OpenGL (so it can
// be benchmarked): interleaved position, normal and color per vertex, and the
// triangle indices.
#include <vector>

#include <Eigen/Core>

namespace skinning::gui {

struct VertexBuffer {
  std::vector<float> data;          // #V x 9: x y z, nx ny nz, r g b
  std::vector<unsigned> triangles;  // #F x 3
};

// V #V x 3, F #F x 3, C #V x 3 colors in [0, 1] or null (then `uniformColor`
// everywhere). Faces indexing outside V (or wrong shapes) give an empty buffer:
// nothing is drawn rather than the GPU reading outside it.
void fillVertexBuffer(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd* C,
                      const Eigen::Vector3f& uniformColor, VertexBuffer& out);

// UV #V x 2 as #V x 2 floats (the texture and checker modes' second vertex buffer, filled once per character:
// the texture coordinates do not change per frame). A UV of another shape gives an empty `out`.
void fillTextureCoordinates(const Eigen::MatrixXd& UV, std::vector<float>& out);

}  // namespace skinning::gui
