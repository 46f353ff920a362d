#pragma once
// PLY output of a triangle mesh with per-vertex values (the viewer's exported
// colour-mode values), and the same values as a CSV table.
//
// The PLY is ASCII ("format ascii 1.0"), every number as the shortest text that
// reads back to the same double (std::to_chars), so the file parses back to
// exactly the values written:
//   ply / format ascii 1.0 / comment ... (one per comment line)
//   element vertex #V / property double x / y / z / property double NAME (one per value column)
//   element face #F / property list uchar int vertex_indices / end_header
//   "x y z v1 v2 ..." per vertex, then "3 a b c" per triangle (0-based)
// Property names must be non-empty and made of letters, digits and '_' (they
// are single tokens of the header), and differ from x, y, z and each other.
// Files are written atomically (output_file.h); Error names the path or the
// bad argument.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace skinning::io {

// One per-vertex value column: a name (PLY property, CSV column) and #V values.
struct VertexColumn {
  std::string name;
  Eigen::VectorXd values;
};

// V #V x 3, F #F x 3 (indices in [0, #V)), columns each #V values (Error otherwise).
void writePly(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const std::vector<VertexColumn>& columns, const std::vector<std::string>& comments = {});
void writePly(const std::filesystem::path& path, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
              const std::vector<VertexColumn>& columns, const std::vector<std::string>& comments = {});

// CSV: one "# comment" line per comment, a header "vertex,NAME1,NAME2,..."
// (names quoted with "" when they hold a comma or a quote), then one row per
// vertex: its index and the columns' values (shortest exact text; NaN as "nan").
// Every column must have the same number of values (Error otherwise).
void writeVertexCsv(std::ostream& out, const std::vector<VertexColumn>& columns,
                    const std::vector<std::string>& comments = {});
void writeVertexCsv(const std::filesystem::path& path, const std::vector<VertexColumn>& columns,
                    const std::vector<std::string>& comments = {});

}  // namespace skinning::io
