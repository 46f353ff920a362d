// skinning-viewer: the Qt host. Interactive by default; with --screenshot or
// --record it renders figures and animations without user interaction (run it
// under xvfb-run where there is no display).
//
//   skinning-viewer [DIR] [--handles NAME] [--solver NAME] [--deformer NAME] [--compare NAME]
//                   [--param k=v] [--compare-param k=v] [--handles-param k=v] [--solver-param k=v]
//                   [--color shading|handles|handle|weights|bones] [--bone K] [--no-skeleton] [--no-mesh]
//                   [--duration D] [--time T] [--yaw DEG] [--pitch DEG] [--size WxH] [--obj FILE.obj]
//                   [--screenshot FILE.png | --record FILE.gif [--frames N]]
#include <QApplication>
#include <QDir>
#include <QSurfaceFormat>
#include <filesystem>
#include <iostream>

#include "../cli/arguments.h"
#include "gif_writer.h"
#include "main_window.h"
#include "skinning/error.h"

using namespace skinning;

int main(int argc, char** argv) {
  QSurfaceFormat format;
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  format.setSamples(4);
  QSurfaceFormat::setDefaultFormat(format);
  QApplication app(argc, argv);
  try {
    const cli::Arguments args(
        argc, argv, 1,
        {"handles", "solver", "deformer", "compare", "param", "compare-param", "handles-param", "solver-param", "color",
         "bone", "duration", "time", "yaw", "pitch", "size", "screenshot", "record", "frames", "obj"},
        {"no-skeleton", "no-mesh"});
    if (args.helpRequested()) {
      std::cout << "usage: skinning-viewer [DIR] [--handles NAME] [--solver NAME] [--deformer NAME] [--compare NAME]\n"
                   "       [--param k=v] [--compare-param k=v] [--handles-param k=v] [--solver-param k=v]\n"
                   "       [--color shading|handles|handle|weights|bones] [--bone K] [--no-skeleton] [--no-mesh] "
                   "[--duration D]\n"
                   "       [--time T] [--yaw DEG] [--pitch DEG] [--size WxH] [--obj FILE.obj (shown instead of the "
                   "deformation)]\n"
                   "       [--screenshot FILE.png | --record FILE.gif [--frames N]]\n";
      return 0;
    }
    gui::ViewerSettings settings;
    settings.dataset = args.positional().empty() ? QString(SKINNING_SOURCE_DATA_DIR "/default")
                                                 : QString::fromStdString(args.positional()[0]);
    settings.handles = {args.value("handles", "file"), args.all("handles-param")};
    settings.solver = {args.value("solver", "harmonic"), args.all("solver-param")};
    settings.deformer = {args.value("deformer", "lbs"), args.all("param")};
    if (auto compare = args.value("compare")) settings.compare = MethodChoice{*compare, args.all("compare-param")};
    settings.colorMode = QString::fromStdString(args.value("color", "shading"));
    settings.bone = static_cast<int>(args.integer("bone", 0));
    settings.duration = args.number("duration", 0.0);
    settings.time = args.number("time", 0.0);
    settings.yaw = args.number("yaw", 0.0);
    settings.pitch = args.number("pitch", 10.0);
    settings.showSkeleton = !args.has("no-skeleton");
    settings.showMesh = !args.has("no-mesh");
    settings.staticMesh = QString::fromStdString(args.value("obj", ""));

    PluginManager plugins;
    plugins.loadDefaultPaths();
    gui::MainWindow window(plugins, settings);
    if (auto size = args.value("size")) {
      const auto x = size->find('x');
      if (x == std::string::npos) throw Error("--size must be WIDTHxHEIGHT");
      window.resize(std::stoi(size->substr(0, x)), std::stoi(size->substr(x + 1)));
    }
    window.show();

    const auto screenshot = args.value("screenshot");
    const auto record = args.value("record");
    if (!screenshot && !record) return app.exec();

    if (!window.waitUntilReady()) throw Error("setting up the methods failed: " + window.lastError().toStdString());
    if (screenshot) {
      const QImage image = window.renderAt(settings.time);
      if (!image.save(QString::fromStdString(*screenshot))) throw Error(*screenshot + ": cannot write image");
      std::cout << "wrote " << *screenshot << " (" << image.width() << "x" << image.height() << ")\n";
    }
    if (record) {
      const long long frames = args.integer("frames", 48);
      if (frames < 2) throw Error("--frames must be at least 2");
      const double D = window.duration();
      QImage first = window.renderAt(0.0);
      const int w = first.width() / 2 * 2, h = first.height() / 2 * 2;
      // Frames span the whole duration, so the GIF plays in real time.
      gui::GifWriter gif(QString::fromStdString(*record), w, h, (frames - 1) / D);
      gif.add(first);
      for (long long i = 1; i < frames; ++i) gif.add(window.renderAt(D * static_cast<double>(i) / (frames - 1)));
      gif.close();
      std::cout << "wrote " << *record << " (" << frames << " frames over " << D << " s, " << w << "x" << h << ")\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "skinning-viewer: error: " << e.what() << '\n';
    return 1;
  }
}
