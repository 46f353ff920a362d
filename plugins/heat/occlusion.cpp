// The only file of the `heat` plugin that includes CGAL.
#include "occlusion.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace skinning::plugins {
namespace {

// Exact predicates: do_intersect never misses a crossing through rounding.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Segment = Kernel::Segment_3;
using Triangle = Kernel::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Point point(const Eigen::MatrixXd& V, int row) { return {V(row, 0), V(row, 1), V(row, 2)}; }

}  // namespace

struct TriangleOcclusion::Impl {
  std::vector<Triangle> triangles;  // the tree refers to these: built once, never changed
  Tree tree;
};

TriangleOcclusion::TriangleOcclusion(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const std::vector<bool>& skip)
    : impl_(std::make_unique<Impl>()) {
  impl_->triangles.reserve(static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (!skip.empty() && skip[static_cast<std::size_t>(f)]) continue;
    impl_->triangles.emplace_back(point(V, F(f, 0)), point(V, F(f, 1)), point(V, F(f, 2)));
  }
  if (!impl_->triangles.empty()) {
    impl_->tree.insert(impl_->triangles.cbegin(), impl_->triangles.cend());
    impl_->tree.build();
  }
}

TriangleOcclusion::~TriangleOcclusion() = default;

bool TriangleOcclusion::blocked(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (impl_->triangles.empty()) return false;
  const Segment segment(Point(a.x(), a.y(), a.z()), Point(b.x(), b.y(), b.z()));
  if (segment.is_degenerate()) return false;
  return impl_->tree.do_intersect(segment);
}

int TriangleOcclusion::triangleCount() const { return static_cast<int>(impl_->triangles.size()); }

}  // namespace skinning::plugins
