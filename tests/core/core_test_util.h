#pragma once
// Helpers shared by the core suites: small skeletons, reading files back and
// checks of error messages (scratch folders: scratch_folder.h in tests/support).
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "scratch_folder.h"  // ScratchFolder, the scratch folder of every suite
#include "skinning/error.h"
#include "skinning/skeleton.h"

namespace skinning::test {

// The rotation by `degrees` about `axis` (any length).
inline Eigen::Quaterniond about(const Eigen::Vector3d& axis, double degrees) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * 3.14159265358979323846 / 180.0, axis.normalized()));
}

// Bone 0 from the origin to (1,0,0), bone 1 from (1,0,0) to (2,0,0), parent 0.
inline Skeleton twoBoneChain() {
  Eigen::MatrixXd heads(2, 3), tails(2, 3);
  heads << 0, 0, 0, 1, 0, 0;
  tails << 1, 0, 0, 2, 0, 0;
  Eigen::MatrixXi edges(1, 2);
  edges << 0, 1;
  return Skeleton(heads, tails, edges);
}

// Vertices 0..n-1 split for the block assemblies (LaplacianBlocks, splitBlocks):
// every `leftOutEvery`-th left out, of the rest every `fixedEvery`-th fixed, the
// others free; index maps with -1 for vertices not in the set.
struct VertexSplit {
  Eigen::VectorXi freeIndex, fixedIndex;
  std::vector<int> freeVertices, fixedVertices;
};
inline VertexSplit splitVertices(Eigen::Index n, int fixedEvery, int leftOutEvery) {
  VertexSplit s;
  s.freeIndex = Eigen::VectorXi::Constant(n, -1);
  s.fixedIndex = Eigen::VectorXi::Constant(n, -1);
  for (int v = 0; v < n; ++v) {
    if (v % leftOutEvery == 0) continue;
    if (v % fixedEvery == 0) {
      s.fixedIndex(v) = static_cast<int>(s.fixedVertices.size());
      s.fixedVertices.push_back(v);
    } else {
      s.freeIndex(v) = static_cast<int>(s.freeVertices.size());
      s.freeVertices.push_back(v);
    }
  }
  return s;
}

inline std::string readFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Success when `f` throws a skinning::Error whose message contains `fragment`.
inline ::testing::AssertionResult throwsError(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find(fragment) == std::string::npos)
      return ::testing::AssertionFailure() << "message '" << what << "' lacks '" << fragment << "'";
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-skinning exception: " << e.what();
  }
  return ::testing::AssertionFailure() << "no error thrown (expected one mentioning '" << fragment << "')";
}

// Success when `f` throws a FileError naming the file `fileName` (by its last
// component), at line `line` (0: the error is about the whole file), with a
// message containing `problem`; what() must read "PATH:LINE: ..." accordingly.
inline ::testing::AssertionResult throwsFileError(const std::function<void()>& f, const std::string& fileName, int line,
                                                  const std::string& problem) {
  try {
    f();
  } catch (const FileError& e) {
    const std::string what = e.what();
    if (std::filesystem::path(e.file()).filename() != fileName)
      return ::testing::AssertionFailure()
             << "error names file '" << e.file() << "', expected '" << fileName << "': " << what;
    if (e.line() != line)
      return ::testing::AssertionFailure() << "error at line " << e.line() << ", expected " << line << ": " << what;
    // Built with += : GCC 12 warns falsely (-Wrestrict) on ":" + std::to_string(line).
    std::string prefix = e.file();
    if (line > 0) {
      prefix += ':';
      prefix += std::to_string(line);
    }
    prefix += ": ";
    if (what.rfind(prefix, 0) != 0)
      return ::testing::AssertionFailure() << "message does not start with '" << prefix << "': " << what;
    if (what.find(problem) == std::string::npos)
      return ::testing::AssertionFailure() << "message lacks '" << problem << "': " << what;
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw something else than a FileError: " << e.what();
  }
  return ::testing::AssertionFailure() << "no error thrown (expected " << fileName << ":" << line << ": " << problem
                                       << ")";
}

}  // namespace skinning::test
