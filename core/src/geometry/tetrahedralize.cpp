#include "skinning/geometry/tetrahedralize.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <signal.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "skinning/error.h"

extern char** environ;

namespace skinning {
namespace {

namespace fs = std::filesystem;

// A fresh folder under the system's temporary folder, removed with the object.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "skinning-tetgen-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw Error("tetrahedralize: cannot make a temporary folder: " + pattern);
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void writePoly(const fs::path& file, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
               const Eigen::MatrixXd& points) {
  std::ofstream out(file);
  out.precision(17);
  out << V.rows() + points.rows() << " 3 0 0\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) out << i << ' ' << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    out << V.rows() + i << ' ' << points(i, 0) << ' ' << points(i, 1) << ' ' << points(i, 2) << '\n';
  out << F.rows() << " 0\n";
  for (Eigen::Index f = 0; f < F.rows(); ++f) out << "1\n3 " << F(f, 0) << ' ' << F(f, 1) << ' ' << F(f, 2) << '\n';
  out << "0\n0\n";  // no holes, no regions
  if (!out) throw Error("tetrahedralize: cannot write " + file.string());
}

// The next line of `in` that is not empty or a comment, as a stream.
bool nextRecord(std::istream& in, std::istringstream& record) {
  std::string line;
  while (std::getline(in, line)) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    record.clear();
    record.str(line);
    return true;
  }
  return false;
}

template <typename Matrix>
Matrix readTable(const fs::path& file, int columns) {
  std::ifstream in(file);
  if (!in) throw Error("tetrahedralize: TetGen wrote no " + file.filename().string());
  std::istringstream record;
  long count = 0, width = 0;
  if (!nextRecord(in, record) || !(record >> count >> width) || count < 0 || width != columns)
    throw Error("tetrahedralize: " + file.filename().string() + ": bad header");
  Matrix M(count, columns);
  for (long r = 0; r < count; ++r) {
    long index = 0;
    if (!nextRecord(in, record) || !(record >> index)) throw Error("tetrahedralize: " + file.string() + ": short file");
    if (index != r)
      throw Error("tetrahedralize: " + file.filename().string() + ": row " + std::to_string(r) + " is numbered " +
                  std::to_string(index));
    for (int c = 0; c < columns; ++c)
      if (!(record >> M(r, c)))
        throw Error("tetrahedralize: " + file.filename().string() + ": bad row " + std::to_string(r));
  }
  return M;
}

std::string tail(const fs::path& file, std::size_t characters = 400) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.size() > characters) text = "..." + text.substr(text.size() - characters);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

// Runs `arguments` (arguments[0] looked up in PATH) with its output in `log`;
// returns the exit status, or -1 when it did not start.
int runProgram(std::vector<std::string> arguments, const fs::path& log, const std::function<bool()>& keepGoing) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (std::string& a : arguments) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int started = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (started != 0) return -1;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return -1;
    if (keepGoing && !keepGoing()) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      throw Cancelled();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!WIFEXITED(status)) return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return WEXITSTATUS(status);
}

}  // namespace

TetMesh tetrahedralizeSurface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& points,
                              const TetrahedralizeOptions& options, const std::function<bool()>& keepGoing) {
  if (V.cols() != 3 || F.cols() != 3 || (points.rows() > 0 && points.cols() != 3))
    throw Error("tetrahedralize: V, F and points need 3 columns");
  if (F.rows() == 0) throw Error("tetrahedralize: no triangles");
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) throw Error("tetrahedralize: a face index is outside V");
  if (!(options.maxTetVolume >= 0)) throw Error("tetrahedralize: the largest tetrahedron volume must be >= 0");
  ScratchFolder folder;
  const fs::path input = folder.path() / "solid.poly", log = folder.path() / "tetgen.log";
  writePoly(input, V, F, points);
  std::string switches = "-pYqzQ";
  if (options.maxTetVolume > 0) {
    char volume[64];
    std::snprintf(volume, sizeof volume, "a%.9g", options.maxTetVolume);
    switches += volume;
  }
  const int status = runProgram({"tetgen", switches, input.string()}, log, keepGoing);
  if (status == -1 || status == 127)
    throw Error("tetrahedralize: cannot run the `tetgen` program (install the Debian package `tetgen`)");
  if (status != 0)
    throw Error("tetrahedralize: TetGen failed (exit status " + std::to_string(status) + "): " + tail(log));
  TetMesh mesh;
  mesh.V = readTable<Eigen::MatrixXd>(folder.path() / "solid.1.node", 3);
  mesh.T = readTable<Eigen::MatrixXi>(folder.path() / "solid.1.ele", 4);
  const Eigen::Index given = V.rows() + points.rows();
  if (mesh.V.rows() < given) throw Error("tetrahedralize: TetGen dropped input vertices (duplicates?)");
  const double scale = std::max(1.0, V.cwiseAbs().maxCoeff());
  const double moved =
      std::max((mesh.V.topRows(V.rows()) - V).cwiseAbs().maxCoeff(),
               points.rows() ? (mesh.V.middleRows(V.rows(), points.rows()) - points).cwiseAbs().maxCoeff() : 0.0);
  if (!(moved <= 1e-12 * scale)) throw Error("tetrahedralize: TetGen moved input vertices by " + std::to_string(moved));
  if (mesh.T.size() && (mesh.T.minCoeff() < 0 || mesh.T.maxCoeff() >= mesh.V.rows()))
    throw Error("tetrahedralize: TetGen wrote a tetrahedron index outside its vertices");
  mesh.V.topRows(given).topRows(V.rows()) = V;  // exactly as given (the text round trip is exact to 17 digits)
  if (points.rows()) mesh.V.middleRows(V.rows(), points.rows()) = points;
  return mesh;
}

}  // namespace skinning
