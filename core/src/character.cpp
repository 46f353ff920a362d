#include "skinning/character.h"

#include <algorithm>
#include <fstream>

#include <Eigen/Geometry>

#include "skinning/error.h"
#include "skinning/io/dmat.h"
#include "skinning/io/obj.h"
#include "skinning/io/skeleton_io.h"
#include "skinning/own_skinning.h"

namespace skinning {
namespace {

// Whether an optional file of the folder is there. Input: its path. Output: true
// for a file, false when nothing of that name exists; a directory of that name
// (or a path that cannot be examined) throws FileError rather than being taken
// for the file or for its absence.
bool optionalFile(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) return false;
  if (status.type() == fs::file_type::none) throw FileError(path.string(), 0, "cannot examine: " + ec.message());
  if (fs::is_directory(status)) throw FileError(path.string(), 0, "is a directory, expected a file");
  return true;
}

}  // namespace

Character Character::load(const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(directory)) throw FileError(directory.string(), 0, "not a dataset folder");
  Character c;
  c.directory = directory;
  c.mesh = io::readObj(directory / "rest.obj").mesh;
  if (c.mesh.faceCount() == 0)
    throw FileError((directory / "rest.obj").string(), 0,
                    "the rest mesh has no faces (" + std::to_string(c.mesh.vertexCount()) +
                        " vertices): a truncated file, or not a triangle mesh");
  if (optionalFile(directory / "rest.skel"))
    c.skeleton = io::readSkel(directory / "rest.skel");
  else if (optionalFile(directory / "rest.tgf"))
    c.skeleton = io::readTgf(directory / "rest.tgf");
  else
    throw FileError((directory / "rest.skel").string(), 0, "cannot open file (no rest.skel or rest.tgf)");

  if (optionalFile(directory / "pose.dmat")) {
    const fs::path rootpos = directory / "rootpos.dmat";
    const fs::path times = directory / "times.dmat";
    c.animation = Animation::load(c.skeleton, directory / "pose.dmat", optionalFile(rootpos) ? rootpos : fs::path(),
                                  optionalFile(times) ? times : fs::path());
  } else if (optionalFile(directory / "times.dmat")) {
    throw FileError((directory / "times.dmat").string(), 0, "key times without the frames they time (no pose.dmat)");
  }

  std::vector<fs::path> exampleMeshes;
  for (const auto& entry : fs::directory_iterator(directory)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("eg", 0) == 0 && entry.path().extension() == ".obj") exampleMeshes.push_back(entry.path());
  }
  std::sort(exampleMeshes.begin(), exampleMeshes.end());
  for (const auto& objPath : exampleMeshes) {
    if (!optionalFile(objPath)) throw FileError(objPath.string(), 0, "cannot open file");  // a dangling link
    fs::path posePath = objPath;
    posePath.replace_extension(".dmat");
    if (!optionalFile(posePath)) throw FileError(posePath.string(), 0, "example pose missing for " + objPath.string());
    ExamplePose example;
    example.name = objPath.stem().string();
    example.V = io::readObj(objPath).mesh.V;
    io::expectShape(objPath, example.V.rows(), 3, c.mesh.vertexCount(), 3);
    example.pose = loadPose(c.skeleton, posePath);
    c.examples.push_back(std::move(example));
  }
  if (optionalFile(directory / "W.dmat")) {
    Eigen::MatrixXd W = io::readDmat(directory / "W.dmat");
    io::expectShape(directory / "W.dmat", W.rows(), W.cols(), c.mesh.vertexCount(), c.skeleton.boneCount());
    c.weights = std::move(W);
  }
  return c;
}

Eigen::VectorXi loadHandles(const std::filesystem::path& path, Eigen::Index vertexCount, int boneCount) {
  const Eigen::MatrixXi H = io::readDmatInt(path);
  io::expectShape(path, H.rows(), H.cols(), vertexCount, 1);
  for (Eigen::Index i = 0; i < H.rows(); ++i)
    if (H(i, 0) < -1 || H(i, 0) >= boneCount)
      throw FileError(path.string(), 0,
                      "vertex " + std::to_string(i) + " names bone " + std::to_string(H(i, 0)) + ", outside -1.." +
                          std::to_string(boneCount - 1));
  return H.col(0);
}

std::vector<int> handleCounts(const Eigen::VectorXi& handles, int boneCount) {
  std::vector<int> counts(static_cast<std::size_t>(boneCount), 0);
  for (Eigen::Index i = 0; i < handles.size(); ++i)
    if (handles(i) >= 0 && handles(i) < boneCount) ++counts[handles(i)];
  return counts;
}

Eigen::MatrixXd faceWeights(const Eigen::MatrixXi& F, const Eigen::MatrixXd& W) {
  Eigen::MatrixXd H(F.rows(), W.cols());
  for (Eigen::Index f = 0; f < F.rows(); ++f) H.row(f) = (W.row(F(f, 0)) + W.row(F(f, 1)) + W.row(F(f, 2))) / 3.0;
  return H;
}

Eigen::MatrixXd ownSkinning(const Character& c, const PoseParameters& parameters) {
  if (!c.weights) throw Error("ownSkinning: the character came without skin weights");
  const Eigen::MatrixXd& W = *c.weights;
  if (W.rows() != c.mesh.V.rows() || W.cols() != c.skeleton.boneCount())
    throw Error("ownSkinning: the weights are " + std::to_string(W.rows()) + " x " + std::to_string(W.cols()) +
                ", expected #V x K = " + std::to_string(c.mesh.V.rows()) + " x " +
                std::to_string(c.skeleton.boneCount()));
  const SkeletonPose pose = forwardKinematics(c.skeleton, parameters);
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(c.mesh.V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector4d x = c.mesh.V.row(i).transpose().homogeneous();
    for (Eigen::Index k = 0; k < W.cols(); ++k)
      if (W(i, k) != 0) V.row(i) += W(i, k) * (pose.affine[static_cast<std::size_t>(k)] * x).transpose();
  }
  return V;
}

}  // namespace skinning

namespace skinning {

std::string imageMimeType(const std::vector<unsigned char>& bytes) {
  auto starts = [&](std::initializer_list<unsigned char> prefix, std::size_t at = 0) {
    if (bytes.size() < at + prefix.size()) return false;
    std::size_t i = at;
    for (unsigned char c : prefix)
      if (bytes[i++] != c) return false;
    return true;
  };
  if (starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'})) return "image/png";
  if (starts({0xff, 0xd8, 0xff})) return "image/jpeg";
  if (starts({'B', 'M'})) return "image/bmp";
  if (starts({'G', 'I', 'F', '8'})) return "image/gif";
  if (starts({'R', 'I', 'F', 'F'}) && starts({'W', 'E', 'B', 'P'}, 8)) return "image/webp";
  return {};
}

bool readImageFile(const std::filesystem::path& file, EncodedImage& out, std::string& why) {
  std::error_code ec;
  std::string name = "'";
  name.append(file.string()).append("'");
  if (!std::filesystem::is_regular_file(file, ec)) {
    why = name;
    why.append(std::filesystem::exists(file, ec) ? " is not a regular file" : " does not exist");
    return false;
  }
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) {
    why = "cannot read " + name + ": " + ec.message();
    return false;
  }
  if (size == 0 || size > (std::uintmax_t{512} << 20)) {
    why = name;
    why.append(size == 0 ? " is empty" : " is larger than 512 MiB");
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
    why = "cannot read " + name;
    return false;
  }
  out.encoded = std::move(bytes);
  out.file = file;
  if (out.mimeType.empty()) out.mimeType = imageMimeType(out.encoded);
  return true;
}

}  // namespace skinning
