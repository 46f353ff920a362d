#include "optimized_centers.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>
#include <unordered_map>

#include "skinning/geometry/simd.h"
#include "skinning/parallel.h"

namespace skinning::plugins {
namespace {

constexpr int kMaxDepth = 12;  // at most 2^12 pieces per triangle

// One integration piece in the bucket of the bone pair (j, k), j < k.
struct Entry {
  double wj, wk;  // the piece's weights of bones j and k
  double mass;    // wj * wk * area
  double c[3];    // centroid
};

struct Bucket {
  std::vector<Entry> entries;     // while building
  std::size_t size = 0;           // padded to a multiple of 8
  std::vector<double> soa;        // 6 x size: wj, wk, mass, cx, cy, cz (padding: mass 0), by decreasing mass
  std::vector<double> remaining;  // per chunk of kChunk entries: the mass from its start to the end
};
constexpr std::size_t kChunk = 256;

using simd::v8d;
typedef long long v8l __attribute__((vector_size(64), aligned(8), may_alias));

// sums[0..3] = sum over the bucket's pieces t of m_t exp(-(a wk_t - b wj_t)^2 / sigma^2) (c_t, 1),
// m_t = wj_t wk_t area_t. exp(-z) is evaluated here in 8 lanes: z clamped to 700, z log2(e) rounded
// to n (the 1.5 2^52 trick), r = -z + n ln2 (two-part ln2), e^r by its Taylor polynomial of degree 13
// (|r| <= ln2 / 2: truncation below 1e-17 relative), times 2^-n through the exponent bits. Agrees
// with std::exp to ~1e-15 relative.
// Entries [begin, end) of a bucket of `size` (multiples of 8).
SKINNING_SIMD_CLONES
void similaritySums(std::size_t size, const double* soa, std::size_t begin, std::size_t end, double a, double b,
                    double inverseSigma2, double* sums) {
  const double* wj = soa;
  const double* wk = soa + size;
  const double* mass = soa + 2 * size;
  const double* cx = soa + 3 * size;
  const double* cy = soa + 4 * size;
  const double* cz = soa + 5 * size;
  v8d sx = {0, 0, 0, 0, 0, 0, 0, 0}, sy = sx, sz = sx, sd = sx;
  const v8d shifter = sx + 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  for (std::size_t i = begin; i < end; i += 8) {
    const v8d d = a * SKINNING_LOAD8(wk + i) - b * SKINNING_LOAD8(wj + i);
    v8d z = d * d * inverseSigma2;
    z = z < 700.0 ? z : 700.0;
    const v8d t = z * 1.4426950408889634 + shifter;  // n = round(z log2 e) in the low mantissa bits
    const v8d n = t - shifter;
    // r = n ln2 - z, ln2 in two parts (fdlibm's; n * hi is exact), |r| <= ln2 / 2.
    const v8d r = (n * 6.93147180369123816490e-01 - z) + n * 1.90821492927058770002e-10;
    v8d p = sx + 1.0 / 6227020800.0;
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    // e^-z = e^r 2^-n: subtract n from the exponent field (n <= 1010: the result stays normal).
    const v8l nInt = reinterpret_cast<const v8l&>(t) - reinterpret_cast<const v8l&>(shifter);
    const v8l bits = reinterpret_cast<const v8l&>(p) - (nInt << 52);
    const v8d e = reinterpret_cast<const v8d&>(bits);
    const v8d s = SKINNING_LOAD8(mass + i) * e;
    sx += s * SKINNING_LOAD8(cx + i);
    sy += s * SKINNING_LOAD8(cy + i);
    sz += s * SKINNING_LOAD8(cz + i);
    sd += s;
  }
  double h[4] = {0, 0, 0, 0};
  for (int l = 0; l < 8; ++l) {
    h[0] += sx[l];
    h[1] += sy[l];
    h[2] += sz[l];
    h[3] += sd[l];
  }
  const double ab = a * b;
  for (int c = 0; c < 4; ++c) sums[c] += ab * h[c];
}

void checkProgress(const ProgressCallback& progress, double fraction, const char* stage) {
  if (progress && !progress(fraction, stage)) throw Cancelled();
}

}  // namespace

OptimizedCentersOfRotation::OptimizedCentersOfRotation(CenterOfRotationOptions options) : options_(options) {
  if (!(options.sigma > 0) || !std::isfinite(options.sigma))
    throw Error("cor: sigma must be positive and finite, got " + std::to_string(options.sigma));
  if (!(options.tolerance >= 0) || !(options.tolerance < 1))
    throw Error("cor: tolerance must be in [0, 1), got " + std::to_string(options.tolerance));
  if (!(options.epsilon > 0) || !std::isfinite(options.epsilon))
    throw Error("cor: epsilon must be positive and finite, got " + std::to_string(options.epsilon));
}

void OptimizedCentersOfRotation::bind(const BindInput& input, const ProgressCallback& progress) {
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpuStart = std::clock();
  bound_ = false;
  checkProgress(progress, 0.0, "subdividing");
  const Eigen::MatrixXd& V = input.rest.V;
  const Eigen::MatrixXi& F = input.rest.F;
  const Eigen::Index n = V.rows();
  if (V.cols() != 3) throw Error("cor: rest vertices are " + std::to_string(V.cols()) + " columns wide, expected 3");
  if (!V.allFinite()) throw Error("cor: rest vertices contain NaN or infinite coordinates");
  if (F.rows() > 0 && F.cols() != 3)
    throw Error("cor: faces have " + std::to_string(F.cols()) + " columns, expected 3");
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int c = 0; c < 3; ++c)
      if (F(f, c) < 0 || F(f, c) >= n)
        throw Error("cor: face " + std::to_string(f) + " has vertex index " + std::to_string(F(f, c)) + " outside 0.." +
                    std::to_string(n - 1));
  SparseWeights W = bindWeights(input.weights, n, input.skeleton, 0, "cor", &report_);
  const int K = W.boneCount();

  // ---- 1. integration pieces, bucketed by bone pair --------------------------------------------------------
  std::unordered_map<long long, int> pairIndex;
  std::vector<Bucket> buckets;
  auto bucketOf = [&](int j, int k) -> Bucket& {
    const long long key = static_cast<long long>(j) * K + k;
    auto [it, inserted] = pairIndex.try_emplace(key, static_cast<int>(buckets.size()));
    if (inserted) buckets.emplace_back();
    return buckets[static_cast<std::size_t>(it->second)];
  };
  const double eps2 = options_.epsilon * options_.epsilon;
  std::vector<int> localBone;
  std::vector<double> local;  // 3 x m corner weights, corner-major
  struct Piece {
    Eigen::Vector3d b[3];  // barycentric coordinates of the corners
    int depth;
  };
  std::vector<Piece> stack;
  std::vector<std::pair<int, double>> leafWeights;
  pieces_ = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if ((f & 4095) == 0)
      checkProgress(progress, 0.2 * static_cast<double>(f) / static_cast<double>(F.rows()), "subdividing");
    const int corner[3] = {F(f, 0), F(f, 1), F(f, 2)};
    const Eigen::Vector3d p0 = V.row(corner[0]).transpose(), p1 = V.row(corner[1]).transpose(),
                          p2 = V.row(corner[2]).transpose();
    const double area = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    if (!(area > 0)) continue;  // degenerate: contributes nothing
    localBone.clear();
    for (int c = 0; c < 3; ++c)
      for (int j = W.begin(corner[c]); j < W.end(corner[c]); ++j)
        if (std::find(localBone.begin(), localBone.end(), W.bone(j)) == localBone.end()) localBone.push_back(W.bone(j));
    if (localBone.size() < 2) continue;  // one bone: no pair, no contribution
    std::sort(localBone.begin(), localBone.end());
    const std::size_t m = localBone.size();
    local.assign(3 * m, 0.0);
    for (int c = 0; c < 3; ++c)
      for (int j = W.begin(corner[c]); j < W.end(corner[c]); ++j) {
        const auto at = std::lower_bound(localBone.begin(), localBone.end(), W.bone(j)) - localBone.begin();
        local[c * m + static_cast<std::size_t>(at)] = std::max(0.0, W.weight(j));
      }
    // Gram matrix G = L L^T of the corner weights: the squared weight distance between
    // points of barycentric coordinates a and b is (a - b)^T G (a - b).
    Eigen::Matrix3d G;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        double s = 0;
        for (std::size_t e = 0; e < m; ++e) s += local[r * m + e] * local[c * m + e];
        G(r, c) = s;
      }
    auto distance2 = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      const Eigen::Vector3d d = a - b;
      return d.dot(G * d);
    };
    stack.clear();
    stack.push_back({{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()}, 0});
    while (!stack.empty()) {
      const Piece piece = stack.back();
      stack.pop_back();
      const double d[3] = {distance2(piece.b[0], piece.b[1]), distance2(piece.b[1], piece.b[2]),
                           distance2(piece.b[2], piece.b[0])};
      const int longest = static_cast<int>(std::max_element(d, d + 3) - d);
      if (d[longest] >= eps2 && piece.depth < kMaxDepth) {
        // Split edge (longest, longest + 1) at its midpoint.
        const Eigen::Vector3d& a = piece.b[longest];
        const Eigen::Vector3d& b = piece.b[(longest + 1) % 3];
        const Eigen::Vector3d& c = piece.b[(longest + 2) % 3];
        const Eigen::Vector3d mid = 0.5 * (a + b);
        stack.push_back({{a, mid, c}, piece.depth + 1});
        stack.push_back({{mid, b, c}, piece.depth + 1});
        continue;
      }
      ++pieces_;
      const Eigen::Vector3d bary = (piece.b[0] + piece.b[1] + piece.b[2]) / 3.0;
      const double pieceArea = std::ldexp(area, -piece.depth);
      const Eigen::Vector3d centroid = bary[0] * p0 + bary[1] * p1 + bary[2] * p2;
      leafWeights.clear();
      for (std::size_t e = 0; e < m; ++e) {
        const double w = bary[0] * local[e] + bary[1] * local[m + e] + bary[2] * local[2 * m + e];
        if (w > 0) leafWeights.emplace_back(localBone[e], w);
      }
      for (std::size_t x = 0; x < leafWeights.size(); ++x)
        for (std::size_t y = x + 1; y < leafWeights.size(); ++y) {
          const auto [j, wj] = leafWeights[x];  // j < k: localBone is sorted
          const auto [k, wk] = leafWeights[y];
          bucketOf(j, k).entries.push_back({wj, wk, wj * wk * pieceArea, {centroid.x(), centroid.y(), centroid.z()}});
        }
    }
  }
  entries_ = 0;
  for (Bucket& b : buckets) {
    entries_ += static_cast<long long>(b.entries.size());
    b.size = (b.entries.size() + 7) / 8 * 8;
    std::sort(b.entries.begin(), b.entries.end(), [](const Entry& x, const Entry& y) { return x.mass > y.mass; });
    b.soa.assign(6 * b.size, 0.0);
    for (std::size_t e = 0; e < b.entries.size(); ++e) {
      const Entry& t = b.entries[e];
      b.soa[e] = t.wj;
      b.soa[b.size + e] = t.wk;
      b.soa[2 * b.size + e] = t.mass;
      for (int c = 0; c < 3; ++c) b.soa[(3 + c) * b.size + e] = t.c[c];
    }
    const std::size_t chunks = (b.size + kChunk - 1) / kChunk;
    b.remaining.assign(chunks + 1, 0.0);
    for (std::size_t c = chunks; c-- > 0;) {
      double m = 0;
      for (std::size_t e = c * kChunk; e < std::min(b.size, (c + 1) * kChunk); ++e) m += b.soa[2 * b.size + e];
      b.remaining[c] = b.remaining[c + 1] + m;
    }
    b.entries = std::vector<Entry>();
  }

  // ---- 2. one center per distinct weight row ---------------------------------------------------------------
  // Each vertex's positive weights as (bone, weight) sorted by bone; rows sorted by (count, bones,
  // weights), so equal rows are consecutive and rows with the same bones form runs ("groups").
  std::vector<int> keyStart(static_cast<std::size_t>(n) + 1, 0);
  std::vector<std::pair<int, double>> keys;
  keys.reserve(static_cast<std::size_t>(W.nonZeros()));
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::size_t first = keys.size();
    for (int j = W.begin(i); j < W.end(i); ++j)
      if (W.weight(j) > 0) keys.emplace_back(W.bone(j), W.weight(j));
    std::sort(keys.begin() + static_cast<std::ptrdiff_t>(first), keys.end());
    keyStart[static_cast<std::size_t>(i) + 1] = static_cast<int>(keys.size());
  }
  auto length = [&](int i) { return keyStart[i + 1] - keyStart[i]; };
  auto rowLess = [&](int a, int b) {
    if (length(a) != length(b)) return length(a) < length(b);
    for (int e = 0; e < length(a); ++e)
      if (keys[keyStart[a] + e].first != keys[keyStart[b] + e].first)
        return keys[keyStart[a] + e].first < keys[keyStart[b] + e].first;
    for (int e = 0; e < length(a); ++e)
      if (keys[keyStart[a] + e].second != keys[keyStart[b] + e].second)
        return keys[keyStart[a] + e].second < keys[keyStart[b] + e].second;
    return false;
  };
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), rowLess);
  centers_ = V;
  hasCenter_.assign(static_cast<std::size_t>(n), 0);
  withCenter_ = singleBone_ = distinctRows_ = 0;
  terms_ = 0;
  const double inverseSigma2 = 1.0 / (options_.sigma * options_.sigma);
  const double tolerance = options_.tolerance;
  // Distinct rows: [first, last) ranges of `order`.
  std::vector<std::pair<std::size_t, std::size_t>> distinct;
  for (std::size_t g = 0; g < order.size();) {
    std::size_t e = g + 1;
    while (e < order.size() && !rowLess(order[g], order[e])) ++e;
    distinct.emplace_back(g, e);
    g = e;
  }
  distinctRows_ = static_cast<int>(distinct.size());
  struct Task {
    const Bucket* bucket;
    double a, b, bound;  // bound: of the next chunk
    std::size_t chunk;   // the next chunk
  };
  std::vector<Task> tasks;
  auto lower = [](const Task& p, const Task& q) { return p.bound < q.bound; };
  // Per distinct row: the chunks of its pairs' buckets (each bucket's entries by decreasing mass)
  // in decreasing order of their bound a b m (m: the chunk's mass; the kernel's exp <= 1), until
  // everything left is bounded by tolerance times the denominator so far.
  std::size_t rowsDone = 0;
  for (const auto& [first, last] : distinct) {
    const int i = order[first];
    rowsDone += last - first;
    if ((rowsDone & 255) == 0 || first == 0)
      checkProgress(progress, 0.2 + 0.8 * static_cast<double>(rowsDone) / static_cast<double>(n),
                    "centers of rotation");
    const int nb = length(i);
    if (nb < 2) {  // one bone (or none positive): no pair, no center
      singleBone_ += static_cast<int>(last - first);
      continue;
    }
    tasks.clear();
    double left = 0;  // bound of everything not yet summed
    for (int x = 0; x < nb; ++x)
      for (int y = x + 1; y < nb; ++y) {
        const auto [j, a] = keys[keyStart[i] + x];
        const auto [k, b] = keys[keyStart[i] + y];
        const auto it = pairIndex.find(static_cast<long long>(j) * K + k);
        if (it == pairIndex.end()) continue;
        const Bucket* bucket = &buckets[static_cast<std::size_t>(it->second)];
        tasks.push_back({bucket, a, b, a * b * (bucket->remaining[0] - bucket->remaining[1]), 0});
        left += a * b * bucket->remaining[0];
      }
    std::make_heap(tasks.begin(), tasks.end(), lower);
    double sums[4] = {0, 0, 0, 0};  // numerator x y z, denominator
    while (!tasks.empty() && left > tolerance * sums[3]) {
      std::pop_heap(tasks.begin(), tasks.end(), lower);
      Task& task = tasks.back();
      const Bucket& bucket = *task.bucket;
      const std::size_t begin = task.chunk * kChunk, end = std::min(bucket.size, begin + kChunk);
      terms_ += static_cast<long long>(end - begin);
      similaritySums(bucket.size, bucket.soa.data(), begin, end, task.a, task.b, inverseSigma2, sums);
      left -= task.bound;
      if (++task.chunk * kChunk < bucket.size) {
        task.bound = task.a * task.b * (bucket.remaining[task.chunk] - bucket.remaining[task.chunk + 1]);
        std::push_heap(tasks.begin(), tasks.end(), lower);
      } else {
        tasks.pop_back();
      }
    }
    const double den = sums[3];
    if (!(den > 0) || !std::isfinite(den)) continue;
    const Eigen::RowVector3d p(sums[0] / den, sums[1] / den, sums[2] / den);
    if (!p.allFinite()) continue;
    for (std::size_t x = first; x < last; ++x) {
      centers_.row(order[x]) = p;
      hasCenter_[static_cast<std::size_t>(order[x])] = 1;
    }
    withCenter_ += static_cast<int>(last - first);
  }
  checkProgress(progress, 1.0, "centers of rotation");

  weights_ = std::move(W);
  rest_ = V;
  quaternions_ = BoneQuaternions();
  matrices_.assign(static_cast<std::size_t>(K), PackedRow{});
  degenerate_ = 0;
  bound_ = true;
  bindMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  bindCpuMs_ = 1000.0 * static_cast<double>(std::clock() - cpuStart) / CLOCKS_PER_SEC;
}

void OptimizedCentersOfRotation::deform(const SkeletonPose& pose, Eigen::MatrixXd& V) {
  if (!bound_) throw Error("cor: deform() called before bind()");
  const int K = weights_.boneCount();
  if (static_cast<int>(pose.bones.size()) != K)
    throw Error("cor: pose has " + std::to_string(pose.bones.size()) + " bones, the weights " + std::to_string(K));
  stretchWarning_.check(pose, "cor");
  quaternions_.update(pose.bones);
  packBoneMatrices(pose.bones, matrices_);
  const Eigen::Index n = rest_.rows();
  V.resize(n, 3);
  const SparseWeights& W = weights_;
  degenerate_ = parallelSum(n, kVertexGrain, 0, [&](std::int64_t chunkBegin, std::int64_t chunkEnd) {
    int degenerate = 0;
    double q[4];
    for (Eigen::Index i = chunkBegin; i < chunkEnd; ++i) {
      const int begin = W.begin(i), end = W.end(i);
      const double x = rest_(i, 0), y = rest_(i, 1), z = rest_(i, 2);
      if (end - begin == 1 && W.weight(begin) == 1.0) {  // one bone: its rigid transform
        const double* m = matrices_[static_cast<std::size_t>(W.bone(begin))].value;
        V(i, 0) = m[0] * x + m[3] * y + m[6] * z + m[9];
        V(i, 1) = m[1] * x + m[4] * y + m[7] * z + m[10];
        V(i, 2) = m[2] * x + m[5] * y + m[8] * z + m[11];
        continue;
      }
      if (!blendRotation(W, quaternions_, i, q)) ++degenerate;
      // LBS of the center: (sum_k w_k [R_k | t_k]) [p*; 1].
      double M[12] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
      for (int j = begin; j < end; ++j) {
        const double* m = matrices_[static_cast<std::size_t>(W.bone(j))].value;
        const double w = W.weight(j);
        for (int e = 0; e < 12; ++e) M[e] += w * m[e];
      }
      const double px = centers_(i, 0), py = centers_(i, 1), pz = centers_(i, 2);
      const Eigen::Vector3d r = rotateByQuaternion(q, Eigen::Vector3d(x - px, y - py, z - pz));
      V(i, 0) = r.x() + (M[0] * px + M[3] * py + M[6] * pz + M[9]);
      V(i, 1) = r.y() + (M[1] * px + M[4] * py + M[7] * pz + M[10]);
      V(i, 2) = r.z() + (M[2] * px + M[5] * py + M[8] * pz + M[11]);
    }
    return degenerate;
  });
}

Statistics OptimizedCentersOfRotation::statistics() const {
  const double n = static_cast<double>(rest_.rows());
  return {{"vertices with a center", withCenter_},
          {"vertices without a center", n - withCenter_},
          {"single-bone vertices", singleBone_},
          {"distinct weight rows", distinctRows_},
          {"integration triangles", static_cast<double>(pieces_)},
          {"bucket entries", static_cast<double>(entries_)},
          {"similarity terms", static_cast<double>(terms_)},
          {"zero-weight vertices", report_.zeroWeightVertices},
          {"degenerate blends", degenerate_},
          {"bind ms", bindMs_},
          {"bind cpu ms", bindCpuMs_}};
}

DeformerInfo OptimizedCentersOfRotation::info() {
  DeformerInfo info;
  info.name = "cor";
  info.description =
      "Optimized centers of rotation (Le & Hodgins 2016): blended quaternion rotation about a per-vertex center "
      "moved by LBS";
  info.parameters = {
      ParameterSpec::number("sigma", 0.1, 0.01, 1.0,
                            "Width of the weight-similarity kernel exp(-(w_pj w_vk - w_pk w_vj)^2 / sigma^2) "
                            "(paper: 0.1)"),
      ParameterSpec::number("epsilon", 0.1, 0.05, 1.5,
                            "Subdivide triangles until the L2 weight distance across every edge is below this "
                            "(paper: 0.1); >= 1.42 never subdivides"),
      ParameterSpec::integer("precision", 9, 3, 17,
                             "Skip the similarity terms whose total is bounded by 10^-precision of a center's "
                             "denominator (moves a center by at most ~2 x that x the mesh size); 17 sums them all")};
  info.capabilities.needsExamples = false;
  info.create = [](const ParameterSet& p) {
    CenterOfRotationOptions o;
    o.sigma = p.number("sigma");
    o.epsilon = p.number("epsilon");
    const long long precision = p.integer("precision");
    o.tolerance = precision >= 17 ? 0.0 : std::pow(10.0, -static_cast<double>(precision));
    return std::make_unique<OptimizedCentersOfRotation>(o);
  };
  return info;
}

}  // namespace skinning::plugins
