#include "skinning/geometry/cross_section.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "skinning/error.h"

namespace skinning {

Eigen::Vector2d PlaneFrame::toPlane(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - origin;
  return {d.dot(u), d.dot(v)};
}

Eigen::Vector3d PlaneFrame::toWorld(const Eigen::Vector2d& q) const { return origin + q.x() * u + q.y() * v; }

PlaneFrame planeFrame(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  const double length = normal.norm();
  if (!(length > 0) || !std::isfinite(length)) throw Error("planeFrame: the normal must be finite and non-zero");
  PlaneFrame f;
  f.origin = point;
  f.normal = normal / length;
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(f.normal[k]) < std::abs(f.normal[axis])) axis = k;
  f.u = f.normal.cross(Eigen::Vector3d::Unit(axis)).normalized();
  f.v = f.normal.cross(f.u);
  return f;
}

namespace {

// The closed or open piece `order` (indices into the section points) as a loop.
SectionLoop makeLoop(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& order, bool closed,
                     const PlaneFrame& frame) {
  SectionLoop loop;
  const auto n = static_cast<Eigen::Index>(order.size());
  loop.closed = closed;
  loop.points.resize(n, 3);
  loop.plane.resize(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = points[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
    loop.points.row(i) = p.transpose();
    loop.plane.row(i) = frame.toPlane(p).transpose();
  }
  const Eigen::Index segments = closed ? n : n - 1;
  for (Eigen::Index i = 0; i < segments; ++i)
    loop.perimeter += (loop.plane.row((i + 1) % n) - loop.plane.row(i)).norm();
  if (n == 0) return loop;
  loop.centroid = loop.plane.colwise().mean().transpose();
  if (!closed) return loop;
  // Shoelace about the first point (smaller round-off than about the origin).
  const Eigen::Vector2d base = loop.plane.row(0).transpose();
  double twiceArea = 0;
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d a = loop.plane.row(i).transpose() - base, b = loop.plane.row((i + 1) % n).transpose() - base;
    const double cross = a.x() * b.y() - a.y() * b.x();
    twiceArea += cross;
    moment += cross * (a + b);
  }
  loop.area = 0.5 * std::abs(twiceArea);
  if (twiceArea != 0) loop.centroid = base + moment / (3 * twiceArea);
  return loop;
}

}  // namespace

std::vector<SectionLoop> crossSection(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const PlaneFrame& frame) {
  if (V.cols() != 3 || F.cols() != 3) throw Error("crossSection: V must be #V x 3 and F #F x 3");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()))
    throw Error("crossSection: F indexes a vertex outside V");
  // Above: signed distance >= 0 (a vertex on the plane counts as above).
  const Eigen::VectorXd distance =
      V * frame.normal - Eigen::VectorXd::Constant(V.rows(), frame.origin.dot(frame.normal));
  std::vector<unsigned char> above(static_cast<std::size_t>(V.rows()));
  for (Eigen::Index i = 0; i < V.rows(); ++i) above[static_cast<std::size_t>(i)] = distance[i] >= 0 ? 1 : 0;
  std::vector<Eigen::Vector3d> points;             // one per crossed edge
  std::unordered_map<std::uint64_t, int> pointOf;  // undirected edge -> its point
  std::vector<std::array<int, 2>> segments;        // pairs of points, one per crossed face
  auto edgePoint = [&](int a, int b) {
    const std::uint64_t key =
        (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
    const auto [it, added] = pointOf.emplace(key, static_cast<int>(points.size()));
    if (added) {
      // From the vertex above (d >= 0) to the one below (d < 0): the denominator is > 0.
      const int up = above[static_cast<std::size_t>(a)] ? a : b, down = up == a ? b : a;
      const double t = distance[up] / (distance[up] - distance[down]);
      points.push_back(V.row(up).transpose() + t * (V.row(down) - V.row(up)).transpose());
    }
    return it->second;
  };
  const int* corner[3] = {F.col(0).data(), F.col(1).data(), F.col(2).data()};  // F is column-major
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int v[3] = {corner[0][f], corner[1][f], corner[2][f]};
    const int up = above[static_cast<std::size_t>(v[0])] + above[static_cast<std::size_t>(v[1])] +
                   above[static_cast<std::size_t>(v[2])];
    if (up == 0 || up == 3) continue;  // the face lies on one side
    int crossed[2], count = 0;
    for (int e = 0; e < 3; ++e) {
      const int a = v[e], b = v[(e + 1) % 3];
      if (above[static_cast<std::size_t>(a)] != above[static_cast<std::size_t>(b)]) crossed[count++] = edgePoint(a, b);
    }
    segments.push_back({crossed[0], crossed[1]});
  }

  // The segments at each point (compressed rows), then walks along unused segments.
  const std::size_t P = points.size();
  std::vector<int> start(P + 1, 0), at(2 * segments.size());
  for (const auto& s : segments)
    ++start[static_cast<std::size_t>(s[0]) + 1], ++start[static_cast<std::size_t>(s[1]) + 1];
  for (std::size_t p = 0; p < P; ++p) start[p + 1] += start[p];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t s = 0; s < segments.size(); ++s)
    for (int end : segments[s])
      at[static_cast<std::size_t>(fill[static_cast<std::size_t>(end)]++)] = static_cast<int>(s);
  std::vector<char> used(segments.size(), 0);
  auto nextSegment = [&](int point) {
    for (int i = start[static_cast<std::size_t>(point)]; i < start[static_cast<std::size_t>(point) + 1]; ++i)
      if (!used[static_cast<std::size_t>(at[static_cast<std::size_t>(i)])]) return at[static_cast<std::size_t>(i)];
    return -1;
  };
  // Follows unused segments from `point`, appending the points reached.
  auto walk = [&](int point, std::vector<int>& order) {
    for (int s = nextSegment(point); s >= 0; s = nextSegment(point)) {
      used[static_cast<std::size_t>(s)] = 1;
      const auto& seg = segments[static_cast<std::size_t>(s)];
      point = seg[0] == point ? seg[1] : seg[0];
      order.push_back(point);
    }
  };

  std::vector<SectionLoop> loops;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (used[s]) continue;
    used[s] = 1;
    const int first = segments[s][0];
    std::vector<int> order{first, segments[s][1]};
    walk(order.back(), order);
    const bool closed = order.size() > 2 && order.back() == first;
    if (closed) {
      order.pop_back();
    } else {
      std::vector<int> back;  // the other way from the first point
      walk(first, back);
      order.insert(order.begin(), back.rbegin(), back.rend());
    }
    loops.push_back(makeLoop(points, order, closed, frame));
  }
  return loops;
}

bool insidePolygon(const Eigen::MatrixXd& P, const Eigen::Vector2d& q) {
  bool inside = false;
  const Eigen::Index n = P.rows();
  for (Eigen::Index i = 0, j = n - 1; i < n; j = i++) {
    const double yi = P(i, 1), yj = P(j, 1);
    if ((yi > q.y()) != (yj > q.y())) {
      const double x = P(j, 0) + (q.y() - yj) / (yi - yj) * (P(i, 0) - P(j, 0));
      if (q.x() < x) inside = !inside;
    }
  }
  return inside;
}

namespace {
// Distance from q to the closed polyline P (n x 2).
double distanceToPolyline(const Eigen::MatrixXd& P, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Index n = P.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d a = P.row(i).transpose(), b = P.row((i + 1) % n).transpose(), ab = b - a;
    const double squared = ab.squaredNorm();
    const double t = squared > 0 ? std::clamp((q - a).dot(ab) / squared, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - q).norm());
  }
  return best;
}
}  // namespace

int loopAround(const std::vector<SectionLoop>& loops, const Eigen::Vector2d& q) {
  int inside = -1, nearest = -1;
  double nearestDistance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < loops.size(); ++i) {
    const SectionLoop& loop = loops[i];
    if (!loop.closed || loop.plane.rows() == 0) continue;
    if (insidePolygon(loop.plane, q)) {
      if (inside < 0 || loop.area < loops[static_cast<std::size_t>(inside)].area) inside = static_cast<int>(i);
    } else if (const double d = distanceToPolyline(loop.plane, q); d < nearestDistance) {
      nearestDistance = d;
      nearest = static_cast<int>(i);
    }
  }
  return inside >= 0 ? inside : nearest;
}

}  // namespace skinning
