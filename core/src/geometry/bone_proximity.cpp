#include "skinning/geometry/bone_proximity.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include <CGAL/K_neighbor_search.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits.h>

namespace skinning {
namespace {

// A vertex as a kd-tree point: its coordinates and its row in V.
struct TreePoint {
  double xyz[3];
  int vertex;
};

struct TreePointCoordinates {
  using result_type = const double*;
  const double* operator()(const TreePoint& p) const { return p.xyz; }
  const double* operator()(const TreePoint& p, int) const { return p.xyz + 3; }  // past-the-end
};

using Traits = CGAL::Search_traits<double, TreePoint, const double*, TreePointCoordinates, CGAL::Dimension_tag<3>>;
using Tree = CGAL::Kd_tree<Traits>;
using Rectangle = CGAL::Kd_tree_rectangle<double, CGAL::Dimension_tag<3>>;

struct Segment {
  Eigen::Vector3d a, direction;  // points a + t direction, t in [0, 1]
  double inverseSquaredLength;

  Segment(const Eigen::Vector3d& from, const Eigen::Vector3d& to)
      : a(from), direction(to - from), inverseSquaredLength(0.0) {
    const double squaredLength = direction.squaredNorm();
    if (squaredLength > 0) inverseSquaredLength = 1.0 / squaredLength;
  }
  double along(const Eigen::Vector3d& p) const { return (p - a).dot(direction) * inverseSquaredLength; }
  double squaredDistance(const Eigen::Vector3d& p) const {
    const double t = std::clamp(along(p), 0.0, 1.0);
    return (a + t * direction - p).squaredNorm();
  }

  // A lower bound of the squared distance from the segment to any point of r:
  // the larger of (1) the gap between r and the segment's bounding box and
  // (2) the distance from r's centre to the segment minus r's half diagonal.
  double squaredDistanceLowerBound(const Rectangle& r) const {
    const Eigen::Vector3d b = a + direction;
    double gap = 0.0;
    Eigen::Vector3d centre;
    double halfDiagonal = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double lo = r.min_coord(i), hi = r.max_coord(i);
      const double d = std::max({0.0, lo - std::max(a(i), b(i)), std::min(a(i), b(i)) - hi});
      gap += d * d;
      centre(i) = 0.5 * (lo + hi);
      halfDiagonal += 0.25 * (hi - lo) * (hi - lo);
    }
    const double fromCentre = std::max(0.0, std::sqrt(squaredDistance(centre)) - std::sqrt(halfDiagonal));
    return std::max(gap, fromCentre * fromCentre);
  }
  // The squared distance from the segment to the farthest point of r (a corner:
  // the distance to a segment is convex).
  double squaredDistanceUpperBound(const Rectangle& r) const {
    double farthest = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
      Eigen::Vector3d p;
      for (int i = 0; i < 3; ++i) p(i) = (corner >> i) & 1 ? r.max_coord(i) : r.min_coord(i);
      farthest = std::max(farthest, squaredDistance(p));
    }
    return farthest;
  }
};

Eigen::Vector3d position(const TreePoint& p) { return {p.xyz[0], p.xyz[1], p.xyz[2]}; }

// Point-to-segment distance for CGAL::K_neighbor_search (a GeneralDistance);
// "transformed" distances are squared distances.
struct SegmentDistance {
  using D = CGAL::Dimension_tag<3>;
  using FT = double;
  using Point_d = TreePoint;
  using Query_item = Segment;

  double transformed_distance(const Segment& s, const TreePoint& p) const { return s.squaredDistance(position(p)); }
  double min_distance_to_rectangle(const Segment& s, const Rectangle& r) const {
    return s.squaredDistanceLowerBound(r);
  }
  double max_distance_to_rectangle(const Segment& s, const Rectangle& r) const {
    return s.squaredDistanceUpperBound(r);
  }
  double transformed_distance(double d) const { return d * d; }
  double inverse_of_transformed_distance(double d) const { return std::sqrt(d); }
};

// The capsule of squared radius `squaredRadius` around a segment, as a range
// query for Kd_tree::search (a FuzzyQueryItem).
struct CapsuleQuery {
  using Point_d = TreePoint;
  using FT = double;
  using D = CGAL::Dimension_tag<3>;

  Segment segment;
  double squaredRadius;

  bool contains(const TreePoint& p) const { return segment.squaredDistance(position(p)) <= squaredRadius; }
  bool inner_range_intersects(const Rectangle& r) const {
    return segment.squaredDistanceLowerBound(r) <= squaredRadius;
  }
  bool outer_range_contains(const Rectangle& r) const { return segment.squaredDistanceUpperBound(r) <= squaredRadius; }
};

}  // namespace

struct BoneProximity::Impl {
  std::vector<TreePoint> points;
  Tree tree;
};

BoneProximity::BoneProximity(const Eigen::MatrixXd& V) : impl_(std::make_unique<Impl>()) {
  impl_->points.resize(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    impl_->points[v] = TreePoint{{V(v, 0), V(v, 1), V(v, 2)}, static_cast<int>(v)};
  impl_->tree.insert(impl_->points.begin(), impl_->points.end());
  impl_->tree.build();
}

BoneProximity::~BoneProximity() = default;

Eigen::Index BoneProximity::vertexCount() const { return static_cast<Eigen::Index>(impl_->points.size()); }

double BoneProximity::nearestVertexDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (impl_->points.empty()) return std::numeric_limits<double>::infinity();
  using Search = CGAL::K_neighbor_search<Traits, SegmentDistance>;
  const Search search(impl_->tree, Segment(a, b), 1);
  return std::sqrt(search.begin()->second);
}

std::vector<BoneProximity::Hit> BoneProximity::verticesWithin(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                              double radius) const {
  std::vector<TreePoint> inside;
  const CapsuleQuery query{Segment(a, b), radius * radius};
  if (radius >= 0 && !impl_->points.empty()) impl_->tree.search(std::back_inserter(inside), query);
  std::vector<Hit> hits;
  hits.reserve(inside.size());
  for (const TreePoint& p : inside) {
    const Eigen::Vector3d x = position(p);
    hits.push_back({p.vertex, std::sqrt(query.segment.squaredDistance(x)), query.segment.along(x)});
  }
  return hits;
}

}  // namespace skinning
