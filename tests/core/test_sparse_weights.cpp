// SparseWeights::fromDense against a row-by-row reference written here, its
// layout (dominant bone first, then bone order; cut rows by decreasing weight),
// its errors, and its independence of the thread count; timesFixedValues; the
// huge-page allocation helpers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <random>

#include "skinning/error.h"
#include "skinning/geometry/sparse_weights.h"
#include "skinning/geometry/weight_problem.h"
#include "skinning/huge_pages.h"
#include "skinning/parallel.h"

using namespace skinning;

namespace {

// Random weights: each row has a random number of influences (some rows none,
// some with ties, a few negative), not normalized.
Eigen::MatrixXd randomWeights(Eigen::Index n, int K, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd W = Eigen::MatrixXd::Zero(n, K);
  for (Eigen::Index i = 0; i < n; ++i) {
    const int influences = static_cast<int>(rng() % (K + 1));
    for (int j = 0; j < influences; ++j) {
      const double r = u(rng);
      W(i, static_cast<int>(rng() % K)) = r < 0.1 ? 0.25 : (r < 0.15 ? -0.01 : 0.05 + u(rng));
    }
    if (influences > 0 && W.row(i).sum() < 0.1) W(i, static_cast<int>(rng() % K)) = 0.5;  // normalizable
  }
  return W;
}

// The reference: row i's influences (|w| > threshold), largest first (ties by
// bone index), the first maxInfluences kept, rescaled to sum 1.
struct Row {
  std::vector<int> bones;
  std::vector<double> weights;
};
Row reference(const Eigen::MatrixXd& W, Eigen::Index i, double threshold, int maxInfluences) {
  std::vector<int> order;
  for (int k = 0; k < W.cols(); ++k)
    if (std::abs(W(i, k)) > threshold) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return W(i, a) > W(i, b); });
  if (maxInfluences > 0 && static_cast<int>(order.size()) > maxInfluences) order.resize(maxInfluences);
  Row r;
  double sum = 0;
  for (int k : order) sum += W(i, k);
  for (int k : order) {
    r.bones.push_back(k);
    r.weights.push_back(W(i, k) / sum);
  }
  return r;
}

}  // namespace

TEST(SparseWeights, AgreesWithARowByRowReferenceAndPutsTheDominantBoneFirst) {
  const Eigen::MatrixXd W = randomWeights(3000, 9, 7);
  for (const int maxInfluences : {0, 3}) {
    SparseWeightOptions options;
    options.maxInfluences = maxInfluences;
    options.threshold = 0.02;
    options.fallbackBone = 4;
    SparseWeightReport report;
    const SparseWeights S = SparseWeights::fromDense(W, options, &report);
    ASSERT_EQ(S.vertexCount(), W.rows());
    int zeroRows = 0, cut = 0;
    for (Eigen::Index i = 0; i < W.rows(); ++i) {
      const Row r = reference(W, i, options.threshold, maxInfluences);
      if (r.bones.empty()) {
        ++zeroRows;
        ASSERT_EQ(S.end(i) - S.begin(i), 1);
        EXPECT_EQ(S.bone(S.begin(i)), 4);
        EXPECT_EQ(S.weight(S.begin(i)), 1.0);
        continue;
      }
      ASSERT_EQ(S.end(i) - S.begin(i), static_cast<int>(r.bones.size())) << "row " << i;
      const bool wasCut = maxInfluences > 0 && (W.row(i).array().abs() > options.threshold).count() > maxInfluences;
      cut += wasCut;
      EXPECT_EQ(S.bone(S.begin(i)), r.bones[0]) << "the dominant bone comes first, row " << i;
      std::vector<std::pair<int, double>> got, expected;
      for (int j = S.begin(i); j < S.end(i); ++j) got.emplace_back(S.bone(j), S.weight(j));
      for (std::size_t j = 0; j < r.bones.size(); ++j) expected.emplace_back(r.bones[j], r.weights[j]);
      if (!wasCut) {
        // After the dominant bone, increasing bone order.
        for (std::size_t j = 2; j < got.size(); ++j) EXPECT_LT(got[j - 1].first, got[j].first) << "row " << i;
        std::sort(got.begin() + 1, got.end());
        std::sort(expected.begin() + 1, expected.end());
      }
      for (std::size_t j = 0; j < got.size(); ++j) {
        EXPECT_EQ(got[j].first, expected[j].first) << "row " << i;
        EXPECT_NEAR(got[j].second, expected[j].second, 1e-15) << "row " << i;
      }
    }
    EXPECT_GT(zeroRows, 0);
    EXPECT_EQ(report.zeroWeightVertices, zeroRows);
    EXPECT_EQ(report.truncatedVertices, cut);
    if (maxInfluences > 0) {
      EXPECT_GT(cut, 0);
    }
  }
}

TEST(SparseWeights, DenseRowsOfEveryBoneAndTheThreadCountGiveTheSameBits) {
  // Dense rows take the fast path (every bone an influence); 40k rows are several chunks.
  Eigen::MatrixXd W = (Eigen::MatrixXd::Random(40000, 12).array() + 1.5).matrix();
  W.row(17).setZero();
  W(17, 3) = 1.0;  // and one sparse row among them
  auto run = [&](int threads) {
    setThreadCount(threads);
    SparseWeights S = SparseWeights::fromDense(W);
    setThreadCount(0);
    return S;
  };
  const SparseWeights one = run(1), two = run(2);
  ASSERT_EQ(one.nonZeros(), two.nonZeros());
  EXPECT_EQ(one.nonZeros(), 39999 * 12 + 1);
  for (Eigen::Index i = 0; i < W.rows(); ++i)
    for (int j = one.begin(i); j < one.end(i); ++j) {
      ASSERT_EQ(one.bone(j), two.bone(j));
      const double a = one.weight(j), b = two.weight(j);
      ASSERT_EQ(std::memcmp(&a, &b, sizeof(double)), 0);
    }
  Eigen::Index dominant;
  W.row(5).maxCoeff(&dominant);
  EXPECT_EQ(one.bone(one.begin(5)), dominant);
  const Eigen::MatrixXd normalized = W.array().colwise() / W.rowwise().sum().array();
  EXPECT_LT((one.toDense() - normalized).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(SparseWeights, ErrorsNameTheFirstOffendingRow) {
  Eigen::MatrixXd W = Eigen::MatrixXd::Constant(20000, 3, 1.0 / 3.0);
  W.row(12000).setZero();
  W.row(15000).setZero();
  try {
    SparseWeights::fromDense(W);
    FAIL() << "a zero row without fallback bone is an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 12000 has no bone influence"), std::string::npos) << e.what();
  }
  W.row(12000) << 1.0, -1.0, 0.0;  // influences that sum to zero cannot be normalized
  W.row(15000) << 0.5, -0.5, 0.0;
  try {
    SparseWeights::fromDense(W, {0, 0.0, 0});
    FAIL() << "a row that sums to zero is an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 12000 sum to"), std::string::npos) << e.what();
  }
  W(19999, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SparseWeights::fromDense(W, {0, 0.0, 0}), Error);
  W(19999, 1) = 1e308;
  W(19999, 2) = 1e308;  // finite entries whose sum overflows are not an error of the input
  W.row(12000).setConstant(0.25);
  W.row(15000).setConstant(0.25);
  const SparseWeights S = SparseWeights::fromDense(W, {0, 0.0, 0, false});
  EXPECT_EQ(S.end(19999) - S.begin(19999), 3);
}

TEST(WeightProblem, TimesFixedValuesIsTheProductWithTheOneHotMatrix) {
  std::mt19937 rng(3);
  const int rows = 300, fixed = 120, K = 5;
  std::vector<Eigen::Triplet<double>> t;
  for (int e = 0; e < 2000; ++e)
    t.emplace_back(static_cast<int>(rng() % rows), static_cast<int>(rng() % fixed),
                   std::ldexp(double(rng() % 1000), -7));
  Eigen::SparseMatrix<double> Afc(rows, fixed);
  Afc.setFromTriplets(t.begin(), t.end());
  HandleSplit split;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(fixed, K);
  for (int c = 0; c < fixed; ++c) {
    split.fixedBone.push_back(static_cast<int>(rng() % K));
    C(c, split.fixedBone.back()) = 1.0;
  }
  const Eigen::MatrixXd expected = Afc * C;
  const Eigen::MatrixXd got = timesFixedValues(Afc, split, K);
  EXPECT_EQ((got - expected).cwiseAbs().maxCoeff(), 0.0);  // dyadic values: exact sums in any order
  EXPECT_THROW(timesFixedValues(Eigen::SparseMatrix<double>(rows, fixed + 1), split, K), Error);
}

TEST(HugePages, TheCholmodAllocatorsKeepContentsAcrossReallocAndAlignMidSizedBlocks) {
  const std::size_t mid = kHugePageAlignedFrom + 12345;  // mapped on its own huge pages
  const std::size_t mappedBefore = hugePageBytesMapped();
  auto* zeroed = static_cast<unsigned char*>(hugePageCalloc(mid, 1));
  ASSERT_NE(zeroed, nullptr);
  EXPECT_EQ(hugePageBytesMapped() - mappedBefore, std::size_t{2} << 20);  // one whole huge page
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(zeroed) % (std::uintptr_t{2} << 20), 0u);
  EXPECT_TRUE(std::all_of(zeroed, zeroed + mid, [](unsigned char c) { return c == 0; }));
  for (std::size_t i = 0; i < mid; ++i) zeroed[i] = static_cast<unsigned char>(i % 251);
  // Grow within its pages, then past them (a new mapping), then out of the range (malloc), then back.
  const std::size_t sizes[] = {mid + 1000, std::size_t{3} << 20, kHugePageMinimum + 7, mid, 100};
  std::size_t kept = mid;
  unsigned char* block = zeroed;
  for (const std::size_t size : sizes) {
    block = static_cast<unsigned char*>(hugePageRealloc(block, size));
    ASSERT_NE(block, nullptr) << size;
    kept = std::min(kept, size);
    for (std::size_t i = 0; i < kept; ++i) ASSERT_EQ(block[i], static_cast<unsigned char>(i % 251)) << size << " " << i;
    for (std::size_t i = kept; i < size; ++i) block[i] = static_cast<unsigned char>(i % 251);
    kept = size;
  }
  hugePageFree(block);
  EXPECT_EQ(hugePageBytesMapped(), mappedBefore);
  // A freed block is kept and handed out again: calloc still gives zeros, malloc the same pages.
  auto* dirty = static_cast<unsigned char*>(hugePageMalloc(mid));
  ASSERT_NE(dirty, nullptr);
  std::memset(dirty, 0xAB, mid);
  hugePageFree(dirty);
  auto* again = static_cast<unsigned char*>(hugePageCalloc(mid, 1));
  ASSERT_EQ(again, dirty);
  EXPECT_TRUE(std::all_of(again, again + mid, [](unsigned char c) { return c == 0; }));
  hugePageFree(again);
  void* small = hugePageMalloc(64);  // an ordinary malloc block
  ASSERT_NE(small, nullptr);
  hugePageFree(small);
  hugePageFree(nullptr);
}

TEST(HugePages, TheAllocatorsAndResizeLargeGiveOrdinaryMemory) {
  const std::size_t bytes = std::size_t{64} << 20;
  auto* zeroed = static_cast<unsigned char*>(adviseCalloc(bytes / 8, 8));
  ASSERT_NE(zeroed, nullptr);
  EXPECT_TRUE(std::all_of(zeroed, zeroed + bytes, [](unsigned char c) { return c == 0; }));
  std::free(zeroed);
  auto* block = static_cast<unsigned char*>(adviseMalloc(bytes));
  ASSERT_NE(block, nullptr);
  std::memset(block, 7, bytes);
  EXPECT_EQ(block[bytes - 1], 7);
  std::free(block);
  adviseHugePages(nullptr, bytes);  // a hint: never fails
  Eigen::MatrixXd M;
  resizeLarge(M, 1 << 20, 3);
  M.setConstant(2.0);
  EXPECT_EQ(M.rows(), 1 << 20);
  EXPECT_EQ(M.sum(), 6.0 * (1 << 20));
}
