#include "skinning/io/skeleton_io.h"

#include <fstream>
#include <iomanip>
#include <map>

#include "skinning/error.h"
#include "skinning/io/output_file.h"
#include "skinning/io/text_reader.h"

namespace skinning::io {
namespace {

Eigen::MatrixXd toMatrix(const std::vector<Eigen::Vector3d>& rows) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) M.row(static_cast<Eigen::Index>(i)) = rows[i];
  return M;
}

Eigen::MatrixXi toEdges(const std::vector<Eigen::Vector2i>& rows) {
  Eigen::MatrixXi E(static_cast<Eigen::Index>(rows.size()), 2);
  for (std::size_t i = 0; i < rows.size(); ++i) E.row(static_cast<Eigen::Index>(i)) = rows[i];
  return E;
}

// Runs the hierarchy validation. Errors about an edge are reported at the line
// that declared it (edgeLines, one per edge), others at the file.
Skeleton build(const std::string& file, const std::vector<Eigen::Vector3d>& heads,
               const std::vector<Eigen::Vector3d>& tails, const std::vector<Eigen::Vector2i>& edges,
               const std::vector<int>& edgeLines) {
  if (heads.empty()) throw FileError(file, 0, "no bones defined");
  std::vector<std::string> locations;
  for (int line : edgeLines) locations.push_back(file + ":" + std::to_string(line));
  try {
    return Skeleton(toMatrix(heads), toMatrix(tails), toEdges(edges), locations);
  } catch (const Error& e) {
    const std::string what = e.what();
    for (std::size_t i = 0; i < locations.size(); ++i) {
      const std::string prefix = locations[i] + ": ";
      if (what.rfind(prefix, 0) == 0) throw FileError(file, edgeLines[i], what.substr(prefix.size()));
    }
    throw FileError(file, 0, what);
  }
}

int toIndex(const TextReader& r, std::string_view token) {
  const long long v = r.toInteger(token);
  if (v < 0 || v > 100000000) r.fail("index " + std::string(token) + " out of range");
  return static_cast<int>(v);
}

}  // namespace

Skeleton readSkel(const std::filesystem::path& path) {
  TextReader r(path);
  std::vector<Eigen::Vector3d> heads, tails;
  std::vector<Eigen::Vector2i> edges;
  std::vector<int> edgeLines;
  while (r.nextLine()) {
    const auto& t = r.tokens();
    if (t.empty() || t[0][0] == '#') continue;
    if (t[0] == "b") {
      if (t.size() != 7)
        r.fail("bone line must be 'b hx hy hz tx ty tz', found " + std::to_string(t.size() - 1) + " numbers");
      heads.emplace_back(r.toDouble(t[1]), r.toDouble(t[2]), r.toDouble(t[3]));
      tails.emplace_back(r.toDouble(t[4]), r.toDouble(t[5]), r.toDouble(t[6]));
      if (heads.back() == tails.back())
        r.fail("bone " + std::to_string(heads.size() - 1) + " has zero length (head equals tail)");
    } else if (t[0] == "p") {
      if (t.size() != 3) r.fail("hierarchy line must be 'p PARENT CHILD'");
      edges.emplace_back(toIndex(r, t[1]), toIndex(r, t[2]));
      edgeLines.push_back(r.lineNumber());
    } else {
      r.fail("unknown statement '" + std::string(t[0]) + "' (expected 'b', 'p' or a '#' comment)");
    }
  }
  return build(r.name(), heads, tails, edges, edgeLines);
}

Skeleton readTgf(const std::filesystem::path& path) {
  TextReader r(path);
  std::map<int, Eigen::Vector3d> joints;
  std::vector<std::pair<Eigen::Vector2i, int>> bones;  // (head joint, tail joint), line
  int section = 0;
  while (r.nextLine()) {
    const auto& t = r.tokens();
    if (t.empty()) continue;
    if (t[0][0] == '#') {
      ++section;
      continue;
    }
    if (section == 0) {
      if (t.size() < 4) r.fail("joint line must be 'index x y z'");
      const int id = toIndex(r, t[0]);
      if (joints.count(id)) r.fail("joint " + std::to_string(id) + " defined twice");
      joints[id] = Eigen::Vector3d(r.toDouble(t[1]), r.toDouble(t[2]), r.toDouble(t[3]));
    } else if (section == 1) {
      if (t.size() < 2) r.fail("bone line must be 'head tail [flags]'");
      const int a = toIndex(r, t[0]), b = toIndex(r, t[1]);
      if (!joints.count(a) || !joints.count(b)) r.fail("bone names a joint that is not defined");
      if (joints[a] == joints[b])
        r.fail("bone " + std::to_string(bones.size()) + " has zero length (joints " + std::to_string(a) + " and " +
               std::to_string(b) + " coincide)");
      bones.push_back({Eigen::Vector2i(a, b), r.lineNumber()});
    }
  }
  std::vector<Eigen::Vector3d> heads, tails;
  std::map<int, int> boneEndingAt;  // tail joint -> bone
  for (std::size_t k = 0; k < bones.size(); ++k) {
    heads.push_back(joints[bones[k].first.x()]);
    tails.push_back(joints[bones[k].first.y()]);
    if (boneEndingAt.count(bones[k].first.y()))
      throw FileError(r.name(), bones[k].second, "two bones end at joint " + std::to_string(bones[k].first.y()));
    boneEndingAt[bones[k].first.y()] = static_cast<int>(k);
  }
  std::vector<Eigen::Vector2i> edges;
  std::vector<int> edgeLines;
  for (std::size_t k = 0; k < bones.size(); ++k) {
    auto it = boneEndingAt.find(bones[k].first.x());
    if (it != boneEndingAt.end()) {
      edges.emplace_back(it->second, static_cast<int>(k));
      edgeLines.push_back(bones[k].second);
    }
  }
  return build(r.name(), heads, tails, edges, edgeLines);
}

Skeleton readSkeleton(const std::filesystem::path& path) {
  if (path.extension() == ".tgf") return readTgf(path);
  return readSkel(path);
}

void writeSkel(const std::filesystem::path& path, const Skeleton& s) {
  writeFileAtomically(path, [&](std::ostream& out) { writeSkel(out, s); });
}

void writeSkel(std::ostream& out, const Skeleton& s) {
  out << "# Skeleton: " << s.boneCount() << " bones (b head tail), hierarchy (p parent child)\n"
      << std::setprecision(17);
  for (int b = 0; b < s.boneCount(); ++b)
    out << "b " << s.heads()(b, 0) << ' ' << s.heads()(b, 1) << ' ' << s.heads()(b, 2) << ' ' << s.tails()(b, 0) << ' '
        << s.tails()(b, 1) << ' ' << s.tails()(b, 2) << '\n';
  const Eigen::MatrixXi E = s.edges();
  for (Eigen::Index e = 0; e < E.rows(); ++e) out << "p " << E(e, 0) << ' ' << E(e, 1) << '\n';
}

}  // namespace skinning::io
