#include "vertex_buffer.h"

#include "skinning/mesh.h"

namespace skinning::gui {

void fillVertexBuffer(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd* C,
                      const Eigen::Vector3f& uniformColor, VertexBuffer& out) {
  if ((F.size() > 0 && (F.cols() != 3 || V.cols() != 3 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))) {
    out.data.clear();
    out.triangles.clear();
    return;
  }
  const Eigen::MatrixXd N = vertexNormals(V, F);  // the mesh deforms every frame
  out.data.resize(static_cast<std::size_t>(V.rows()) * 9);
  const bool colored = C && C->rows() == V.rows() && C->cols() == 3;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    float* d = &out.data[static_cast<std::size_t>(i) * 9];
    for (int k = 0; k < 3; ++k) {
      d[k] = static_cast<float>(V(i, k));
      d[3 + k] = static_cast<float>(N(i, k));
      d[6 + k] = colored ? static_cast<float>((*C)(i, k)) : uniformColor[k];
    }
  }
  out.triangles.resize(static_cast<std::size_t>(F.size()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) out.triangles[static_cast<std::size_t>(3 * f + k)] = static_cast<unsigned>(F(f, k));
}

void fillTextureCoordinates(const Eigen::MatrixXd& UV, std::vector<float>& out) {
  out.resize(static_cast<std::size_t>(UV.cols() == 2 ? UV.rows() * 2 : 0));
  for (Eigen::Index i = 0; UV.cols() == 2 && i < UV.rows(); ++i) {
    out[static_cast<std::size_t>(2 * i)] = static_cast<float>(UV(i, 0));
    out[static_cast<std::size_t>(2 * i + 1)] = static_cast<float>(UV(i, 1));
  }
}

}  // namespace skinning::gui
