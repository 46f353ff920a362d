// skinning demo: every method on one character, headless (the main job without a display).
#include <iomanip>
#include <iostream>

#include "../common.h"
#include "../progress.h"
#include "skinning/error.h"
#include "skinning/frame_export.h"
#include "skinning/io/dmat.h"
#include "skinning/io/output_file.h"

namespace fs = std::filesystem;

namespace skinning::cli {
int runPlugins(const Arguments& args, PluginManager& plugins);

namespace {

int cmdDemo(const Arguments& args, PluginManager& plugins) {
  const fs::path dir = args.positional().empty() ? defaultCharacterPath() : fs::path(args.positional()[0]);
  const fs::path out = args.value("out-dir", "demo-output");
  io::checkWritableDirectory(out);
  const long long frames = frameCount(args, 24, 1);
  // A method that fails is reported and the demo goes on with the others; the
  // exit status says that something failed.
  std::vector<std::string> failed;
  auto report = [&](const std::string& what) {
    const std::string message = currentExceptionMessage();
    std::cout << "FAILED: " << message << '\n';
    std::cerr << "skinning demo: error: " << what << ": " << message << '\n';
    failed.push_back(what);
  };
  std::cout << "== skinning demo on " << fs::weakly_canonical(dir).string() << "\n\n-- plugins\n";
  runPlugins(args, plugins);
  const auto bench =
      Workbench::create(plugins.registry(), std::make_shared<const Character>(loadCharacter(plugins.registry(), dir)));
  const Character& c = bench->character();
  std::cout << "\n-- character: " << c.mesh.vertexCount() << " vertices, " << c.mesh.faceCount() << " faces, "
            << c.skeleton.boneCount() << " bones, " << (c.animation ? c.animation->frameCount() : 0)
            << " reference frames, " << c.examples.size() << " example poses\n";
  animationOf(c);  // the demo plays the animation

  std::cout << "\n-- handles\n";
  const MethodSet setup = bench->resolve({});  // every default
  for (const auto& info : plugins.registry().handleSelectors.all()) {
    std::cout << "  " << std::left << std::setw(10) << info.name << std::right << std::flush;
    try {
      const HandlesResult h = bench->handles({info.name, {}});
      std::cout << (h.value->array() >= 0).count() << " handle vertices in " << std::fixed << std::setprecision(2)
                << h.milliseconds << " ms\n"
                << std::defaultfloat << std::setprecision(6);
    } catch (...) {
      report("handle selector '" + info.name + "'");
    }
  }
  auto session = bench->session();
  if (!setup.handles.name.empty()) session->selectHandles(setup.handles);
  std::cout << "  using '" << (setup.handles.name.empty() ? "none" : setup.handles.name) << "'\n\n-- weights\n";
  {
    ProgressPrinter progress("weights: " + setup.solver.name);
    session->solveWeights(setup.solver, progress.callback());
  }
  const Eigen::MatrixXd& W = session->weights();
  std::cout << "  " << setup.solver.name << ": " << std::fixed << std::setprecision(2) << session->weightsMilliseconds()
            << " ms, partition-of-unity error " << std::scientific
            << (W.rows() == 0 ? 0.0 : (W.rowwise().sum().array() - 1.0).abs().maxCoeff()) << std::defaultfloat
            << std::setprecision(6) << '\n';
  printStatistics(session->weightsResult().statistics, "    ");
  fs::create_directories(out);
  io::writeDmat(out / "weights.dmat", W);
  checkRoomForFrames(out, frames * static_cast<long long>(plugins.registry().deformers.all().size()), c.mesh);

  const double duration = c.animation->defaultDuration();
  std::vector<PoseParameters> poses;
  for (double t : evenTimes(frames, duration)) poses.push_back(c.animation->sample(t, duration));
  std::cout << "\n-- deformers (" << frames << " frames over " << duration << " s, written to " << out.string()
            << ")\n";
  for (const auto& info : plugins.registry().deformers.all()) {
    if (info.capabilities.needsExamples && c.examples.empty()) {
      std::cout << "  " << std::left << std::setw(10) << info.name << std::right << "skipped (needs example poses)\n";
      continue;
    }
    std::cout << "  " << std::left << std::setw(10) << info.name << std::right << std::flush;
    try {
      session->bindDeformer({info.name, {}});
      const double msPerFrame = writeObjFrames(*session, out / info.name, poses);
      std::cout << "bind " << std::fixed << std::setprecision(2) << session->bindMilliseconds() << " ms, "
                << std::setprecision(3) << msPerFrame << " ms per frame (FK + deform)\n"
                << std::defaultfloat << std::setprecision(6);
    } catch (...) {
      report("deformer '" + info.name + "'");
    }
  }
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
    throw Error(std::to_string(failed.size()) + " method(s) failed: " + list + " (the others ran; see above)");
  }
  std::cout << "\ndone: frames are OBJ files under " << out.string() << '\n';
  return 0;
}

}  // namespace

Command demoCommand() {
  return {"demo",
          "skinning demo [DIR] [--out-dir DIR] [--frames N]",
          "headless demo: every selector, harmonic weights, every deformer along the animation (default: data/default)",
          {"out-dir", "frames"},
          {},
          cmdDemo};
}

}  // namespace skinning::cli
