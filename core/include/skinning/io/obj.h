#pragma once
// Wavefront OBJ meshes.
//
// Positions are read in double precision and kept in exactly the order of the
// file's `v` lines, because per-vertex files (handles.dmat, weights, examples)
// index vertices by that order. Faces may be `f a`, `a/b`, `a//c` or `a/b/c`, with
// negative (relative) indices; polygons are split into triangle fans. Each face
// is then added to an OpenMesh triangle mesh: a face that OpenMesh cannot add
// (non-manifold "complex edge"), or that repeats a vertex, is left out and
// reported with its line number instead of silently duplicating or dropping
// vertices as OpenMesh's own reader does.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "skinning/mesh.h"

namespace skinning::io {

struct RejectedFace {
  int line = 0;  // line of the `f` statement in the file
  std::string reason;
};

struct ObjReadResult {
  Mesh mesh;
  std::vector<RejectedFace> rejectedFaces;
  int zeroAreaFaces = 0;  // kept, but reported (they have no well-defined normal)
};

// Reads an OBJ file. Throws FileError on a missing file, a malformed `v` or `f`
// line, NaN/Inf coordinates or an index out of range. Rejected faces and
// zero-area faces are returned and also reported through warn().
ObjReadResult readObj(const std::filesystem::path& path);

// Writes V (#V x 3) and F (#F x 3, 0-based), and optional `l` polylines as
// 2-column index pairs, as OBJ with full double precision. The path version is
// all-or-nothing (output_file.h) and throws Error naming the file on failure.
void writeObj(const std::filesystem::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const Eigen::MatrixXi& edges = Eigen::MatrixXi());
void writeObj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const Eigen::MatrixXi& edges = Eigen::MatrixXi());

}  // namespace skinning::io
