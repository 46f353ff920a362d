#pragma once
// Per-vertex quality metrics of a deformation: how far, and how much the
// surface was stretched, squashed or inflated, comparing a deformed mesh with
// its rest pose (same vertices, same triangles). Used by the viewer's
// difference and quality color maps and by evaluation tools; everything runs
// in O(#V + #F) so it can be evaluated every frame.
//
//   rest, deformed  #V x 3 vertex positions (row i of both is the same vertex)
//   F               #F x 3 vertex indices of the triangles (counter-clockwise)
//
// The functions taking positions or triangles throw Error (naming the function)
// for matrices of the wrong shape and for an index of F outside [0, #V) (naming
// the face and the index). Matrices without rows may have any number of columns.
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace skinning {

// Per-vertex Euclidean distance ||A_i - B_i||.
// A, B  #V x 3 (same shape, else Error). Returns #V.
Eigen::VectorXd vertexDistances(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

struct DistanceSummary {
  double rms = 0, max = 0;    // in model units
  int maxVertex = -1;         // row of the largest distance (-1 when empty)
  double diagonal = 0;        // bounding-box diagonal used for the percentages
  double rmsPercent() const;  // 100 * rms / diagonal (0 if diagonal is 0)
  double maxPercent() const;  // 100 * max / diagonal (0 if diagonal is 0)
};
// d         #V distances (e.g. vertexDistances).
// diagonal  the reference size (e.g. boundingBoxDiagonal of the rest mesh).
// Returns rms = sqrt(mean of d_i^2), the largest d_i and its row (the first one
// on ties), all 0 / -1 for an empty d. A NaN in d is not hidden: rms is NaN and
// max / maxVertex report the first NaN.
DistanceSummary summarizeDistances(const Eigen::VectorXd& d, double diagonal);

// Local area change per vertex: (sum of the areas of the triangles around i in
// `deformed`) / (the same in `rest`) - 1, so 0 = unchanged, -0.5 = half the
// area, +1 = doubled.
// rest, deformed  #V x 3; F  #F x 3. Returns #V. Vertices in no triangle, or
// whose rest one-ring area is 0, get 0.
Eigen::VectorXd vertexAreaChange(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed,
                                 const Eigen::MatrixXi& F);

// Edge-length distortion per vertex: the largest |l/l0 - 1| over the edges of
// F incident to i (l0 rest length, l deformed length; edges with l0 == 0
// ignored). 0 = isometric around i, 1 = some edge doubled (or collapsed).
// rest, deformed  #V x 3; F  #F x 3. Returns #V; vertices in no triangle get 0.
Eigen::VectorXd vertexEdgeDistortion(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed,
                                     const Eigen::MatrixXi& F);

// The same measure for many frames of one mesh: the undirected edges of F
// (each once) and their rest lengths are found at construction (O(#F log #F)),
// so a frame costs one length per edge. rest #V x 3, F #F x 3 (Error as above).
class EdgeDistortionMeter {
 public:
  EdgeDistortionMeter(const Eigen::MatrixXd& rest, const Eigen::MatrixXi& F);
  // deformed: #V x 3 (Error otherwise). Returns #V, equal to vertexEdgeDistortion(rest, deformed, F).
  Eigen::VectorXd operator()(const Eigen::MatrixXd& deformed) const;
  Eigen::Index vertexCount() const { return vertexCount_; }

 private:
  Eigen::Index vertexCount_ = 0;
  std::vector<std::pair<int, int>> edges_;  // i < j, rest length > 0
  std::vector<double> restLength_, inverseRestLength_;
};

// Signed volume enclosed by the triangles (divergence theorem, sum over the
// triangles of det(v0, v1, v2) / 6): positive for a closed surface with
// outward (counter-clockwise seen from outside) triangles. For an open surface
// the value depends on the origin.
// V  #V x 3, F  #F x 3.
double signedVolume(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F);

// True if every undirected edge of F is used by exactly two triangles (a closed
// surface, possibly several components). Orientation is not checked. False for
// an F without triangles and for a triangle repeating a vertex (its collapsed
// edge has no second triangle).
// F  #F x 3, indices >= 0 (else Error).
bool isClosedSurface(const Eigen::MatrixXi& F);

// signedVolume(deformed, F) / signedVolume(rest, F); NaN when
// |rest volume| < 1e-12 * diagonal^3 (diagonal = boundingBoxDiagonal(rest)),
// or when the rest volume is 0.
// Meaningful for closed surfaces only (callers check isClosedSurface and say
// so for open meshes).
// rest, deformed  #V x 3; F  #F x 3.
double volumeRatio(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& deformed, const Eigen::MatrixXi& F);

// Number of weights above `threshold` (strictly) in each row of W.
// W  #V x K. Returns #V.
Eigen::VectorXi influenceCounts(const Eigen::MatrixXd& W, double threshold = 1e-6);

// Twist collapse: the smallest cross-section around a joint, relative to rest
// (1 = none, close to 0 for LBS's candy wrapper at a 180 degree twist). The
// vertices whose rest position lies within a quarter of the bone's length of
// `head` along the bone's axis fall into 8 slices; per slice, the mean distance
// of its vertices from the slice's own centroid across the axis (the posed
// bone's direction, boneLinear * axis, for the deformed mesh), deformed over
// rest; the smallest slice. About each slice's centroid, so a surface that
// drifts as a whole (per-face stitching) keeps 1 and a rigid motion gives 1.
//   rest, posed  #V x 3 (Error otherwise)
//   head, tail   the bone's rest end points
//   boneLinear   the linear 3 x 3 part of the bone's pose transform
// NaN for a bone of zero length or when no vertex lies in the band.
double twistCollapse(const Eigen::MatrixXd& rest, const Eigen::MatrixXd& posed, const Eigen::Vector3d& head,
                     const Eigen::Vector3d& tail, const Eigen::Matrix3d& boneLinear);

}  // namespace skinning
