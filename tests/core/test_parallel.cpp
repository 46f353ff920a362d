// The thread pool's contract (parallel.h) and the promise built on it: every
// per-frame kernel gives bit-identical results for 1 and N threads.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "skinning/error.h"
#include "skinning/geometry/face_rotations.h"
#include "skinning/geometry/poisson_stitching.h"
#include "skinning/geometry/quaternion_blend.h"
#include "skinning/geometry/sparse_cholesky.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/geometry/subdivision.h"
#include "skinning/parallel.h"
#include "skinning/synthetic.h"

using namespace skinning;

namespace {

// Restores the default when a test ends.
struct ThreadScope {
  explicit ThreadScope(int n) { setThreadCount(n); }
  ~ThreadScope() { setThreadCount(0); }
};

bool sameBits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

// A tube subdivided twice (about 19k vertices: several chunks of kVertexGrain)
// with smooth weights over its 4 bones and a bent pose.
struct Scene {
  Character character;
  Eigen::VectorXi handles;
  SparseWeights weights;
  SkeletonPose pose;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene out;
    SyntheticCharacter tube = makeTube();
    out.handles = tube.handles;
    out.character = subdivideCharacter(tube.character, 2, &out.handles);
    const Character& c = out.character;
    const int K = c.skeleton.boneCount();
    Eigen::MatrixXd W(c.mesh.vertexCount(), K);
    for (Eigen::Index i = 0; i < W.rows(); ++i)
      for (int k = 0; k < K; ++k) {
        const double x = c.mesh.V(i, 0) - (k + 0.5);  // bones are 1 long along +x
        W(i, k) = std::exp(-2.0 * x * x);
      }
    W.array().colwise() /= W.rowwise().sum().array();
    out.weights = SparseWeights::fromDense(W, {0, 1e-6});
    out.pose = forwardKinematics(c.skeleton, c.animation->frame(c.animation->frameCount() / 2));
    return out;
  }();
  return s;
}

}  // namespace

TEST(Parallel, EveryIndexIsVisitedOnceInChunksFixedByNAndGrain) {
  ThreadScope threads(2);
  const std::int64_t n = 100003, grain = 1000;
  std::vector<std::atomic<int>> visits(n);
  std::vector<std::atomic<int>> chunkSeen(chunkCount(n, grain));
  parallelChunks(n, grain, [&](std::int64_t c, std::int64_t b, std::int64_t e) {
    EXPECT_EQ(b, c * grain);
    EXPECT_EQ(e, std::min(n, (c + 1) * grain));
    ++chunkSeen[c];
    for (std::int64_t i = b; i < e; ++i) ++visits[i];
  });
  EXPECT_EQ(chunkCount(n, grain), 101);
  for (const auto& v : visits) ASSERT_EQ(v.load(), 1);
  for (const auto& c : chunkSeen) ASSERT_EQ(c.load(), 1);
  parallelFor(0, 7, [](std::int64_t, std::int64_t) { FAIL() << "no chunk for an empty range"; });
}

TEST(Parallel, SumsAreBitIdenticalForAnyThreadCount) {
  // A sum whose value depends on the order of its terms in floating point.
  auto harmonic = [] {
    return parallelSum(1000000, 4096, 0.0, [](std::int64_t b, std::int64_t e) {
      double s = 0;
      for (std::int64_t i = b; i < e; ++i) s += 1.0 / static_cast<double>(i + 1) * (i % 2 ? -1.0 : 1e3);
      return s;
    });
  };
  double one, two, three;
  {
    ThreadScope t(1);
    one = harmonic();
  }
  {
    ThreadScope t(2);
    two = harmonic();
  }
  {
    ThreadScope t(3);  // more threads than this machine may have
    three = harmonic();
  }
  EXPECT_EQ(std::memcmp(&one, &two, sizeof one), 0);
  EXPECT_EQ(std::memcmp(&one, &three, sizeof one), 0);
}

TEST(Parallel, ThreadCountSettingAndErrors) {
  {
    ThreadScope t(3);
    EXPECT_EQ(threadCount(), 3);
  }
  EXPECT_EQ(threadCount(), hardwareThreads());
  EXPECT_THROW(setThreadCount(-1), Error);
  EXPECT_THROW(chunkCount(10, 0), Error);
  // An exception in a chunk reaches the caller.
  EXPECT_THROW(parallelFor(100000, 10,
                           [](std::int64_t b, std::int64_t) {
                             if (b == 5000) throw std::runtime_error("chunk failed");
                           }),
               std::runtime_error);
  // A limit inside withThreadLimit, and the loops still cover everything.
  std::atomic<long long> sum{0};
  withThreadLimit(1, [&] {
    parallelFor(1000, 10, [&](std::int64_t b, std::int64_t e) {
      for (std::int64_t i = b; i < e; ++i) sum += i;
    });
  });
  EXPECT_EQ(sum.load(), 999LL * 1000 / 2);
}

// The per-frame kernels of lbs, dqs, perface (and context, which uses the same
// ones): 1 and 2 (and 4) threads give the same bits.
TEST(Parallel, PerFrameKernelsAreBitIdenticalForOneAndSeveralThreads) {
  const Scene& s = scene();
  ASSERT_GT(s.character.mesh.vertexCount(), 2 * kVertexGrain);
  const Mesh& mesh = s.character.mesh;
  BoneMatrices M;
  packBoneMatrices(s.pose, M);
  BoneQuaternions Q;
  Q.update(s.pose.bones, true);
  BoneMatrices rigid;
  packBoneMatrices(s.pose.bones, rigid);
  FaceRotationBlender blender;
  blender.bind(mesh.F, s.weights);
  std::vector<int> fixed;
  for (Eigen::Index i = 0; i < mesh.vertexCount(); ++i)
    if (s.handles(i) == 0) fixed.push_back(static_cast<int>(i));
  ASSERT_FALSE(fixed.empty());
  PoissonStitching stitching;
  stitching.bind(mesh, fixed);
  Eigen::MatrixXd fixedPositions(static_cast<Eigen::Index>(fixed.size()), 3);
  for (std::size_t r = 0; r < fixed.size(); ++r)
    fixedPositions.row(r) = s.pose.bones[0].apply(mesh.V.row(fixed[r]).transpose()).transpose();

  struct Result {
    Eigen::MatrixXd lbs, dqs, rotations, stitched;
  };
  auto run = [&](int threads) {
    ThreadScope t(threads);
    Result r;
    linearBlend(s.weights, M, mesh.V, r.lbs);
    dualQuaternionBlend(s.weights, Q, rigid, mesh.V, r.dqs);
    std::vector<Eigen::Quaterniond> q;
    blender.blend(s.pose.bones, q);
    r.rotations.resize(static_cast<Eigen::Index>(q.size()), 4);
    std::vector<Eigen::Matrix3d> targets(q.size());
    for (std::size_t f = 0; f < q.size(); ++f) {
      r.rotations.row(static_cast<Eigen::Index>(f)) = q[f].coeffs().transpose();
      targets[f] = q[f].toRotationMatrix();
    }
    stitching.solve(targets, fixedPositions, Eigen::MatrixXd(0, 3), r.stitched);
    return r;
  };
  const Result one = run(1), two = run(2), four = run(4);
  for (const Result* other : {&two, &four}) {
    EXPECT_TRUE(sameBits(one.lbs, other->lbs));
    EXPECT_TRUE(sameBits(one.dqs, other->dqs));
    EXPECT_TRUE(sameBits(one.rotations, other->rotations));
    EXPECT_TRUE(sameBits(one.stitched, other->stitched));
  }
  // And they are not trivially equal: the pose bends the tube.
  EXPECT_GT((one.lbs - mesh.V).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_LT((one.stitched - one.dqs).cwiseAbs().maxCoeff(), 0.5);
}

// Above 150,000 unknowns SparseCholesky factors supernodally and solves with
// its own multi-column kernel: checked against the matrix, for 1 to 9 columns.
TEST(SparseCholesky, LargeSystemsUseTheSupernodalPathAndSolveEveryColumnCount) {
  const int side = 400;  // 160,000 unknowns: a 2D grid Laplacian plus a small shift
  std::vector<Eigen::Triplet<double>> t;
  auto id = [&](int x, int y) { return x * side + y; };
  for (int x = 0; x < side; ++x)
    for (int y = 0; y < side; ++y) {
      double d = 0.01;
      for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int u = x + dx, v = y + dy;
        if (u < 0 || v < 0 || u >= side || v >= side) continue;
        t.emplace_back(id(x, y), id(u, v), -1.0);
        d += 1.0;
      }
      t.emplace_back(id(x, y), id(x, y), d);
    }
  Eigen::SparseMatrix<double> A(side * side, side * side);
  A.setFromTriplets(t.begin(), t.end());
  SparseCholesky solver;
  solver.factor(A, "grid");
  EXPECT_GT(solver.factorNonZeros(), A.nonZeros() / 2);
  for (int columns = 1; columns <= 9; ++columns) {
    const Eigen::MatrixXd X = Eigen::MatrixXd::Random(A.rows(), columns);
    const Eigen::MatrixXd B = A * X;
    EXPECT_LT((solver.solve(B) - X).cwiseAbs().maxCoeff(), 1e-8) << columns << " columns";
  }
}
