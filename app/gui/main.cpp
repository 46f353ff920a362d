// skinning-viewer: the Qt host. Interactive by default; with --screenshot or
// --record it renders figures and animations without user interaction (run it
// under xvfb-run where there is no display).
//
//   skinning-viewer [DIR] [--handles NAME] [--solver NAME] [--deformer NAME] [--compare NAME]
//                   [--param k=v] [--compare-param k=v] [--handles-param k=v] [--solver-param k=v]
//                   [--color shading|handles|handle|weights|bones] [--bone K] [--no-skeleton] [--no-mesh]
//                   [--duration D] [--time T] [--yaw DEG] [--pitch DEG] [--size WxH] [--obj FILE.obj]
//                   [--screenshot FILE.png | --record FILE.gif [--frames N]]
//
// Every option is checked before the display is opened (--help needs none), the
// output paths before anything is rendered, and --bone / --time against the
// character. Images are encoded in memory and written atomically: a failed run
// leaves no file, and an earlier file at the target untouched. Any error (bad
// option, failed set-up of a method, a deformer that fails on a frame, a failed
// write) exits 1 with the message.
#include <QApplication>
#include <QBuffer>
#include <QSurfaceFormat>
#include <algorithm>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "../cli/arguments.h"
#include "gif_writer.h"
#include "main_window.h"
#include "skinning/error.h"
#include "skinning/io/output_file.h"

using namespace skinning;

namespace {

constexpr int kMinWindowSide = 64, kMaxWindowSide = 8192;
constexpr long long kMaxFrames = 10000;
constexpr double kMaxPitch = 89.0;
const std::vector<std::string> kColorModes = {"shading", "handles", "handle", "weights", "bones"};

constexpr const char* kUsage =
    "usage: skinning-viewer [DIR|MODEL] [--animation N|NAME|all] [--handles NAME] [--solver NAME] [--deformer NAME] [--compare NAME]\n"
    "       [--param k=v] [--compare-param k=v] [--handles-param k=v] [--solver-param k=v]\n"
    "       [--color shading|handles|handle|weights|bones] [--bone K] [--no-skeleton] [--no-mesh]\n"
    "       [--duration D] [--time T] [--yaw DEG] [--pitch DEG] [--size WxH]\n"
    "       [--obj FILE.obj (shown instead of the deformation)]\n"
    "       [--screenshot FILE.png | --record FILE.gif [--frames N]]\n"
    "\n"
    "DIR: a character folder (default: the project's data/default). --bone K in [0, bones - 1];\n"
    "--duration D in [0.1, 600] s (default: the animation's); --time T in [0, D]; --pitch in [-89, 89];\n"
    "--size in [64, 8192] pixels a side; --frames N in [2, 10000] (default 48).\n"
    "With --screenshot or --record the viewer renders and exits (under xvfb-run without a display).\n";

std::string formatNumber(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// "WIDTHxHEIGHT": digits, 'x', digits; each side in [kMinWindowSide, kMaxWindowSide].
QSize parseSize(const std::string& text) {
  auto side = [&](std::string_view digits) {
    const bool valid =
        !digits.empty() && std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
    if (!valid) throw Error("--size '" + text + "': expected WIDTHxHEIGHT in pixels, e.g. 1280x800");
    long long value = 0;
    const auto [end, status] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (status != std::errc() || value < kMinWindowSide || value > kMaxWindowSide)
      throw Error("--size " + text + ": width and height must lie in [" + std::to_string(kMinWindowSide) + ", " +
                  std::to_string(kMaxWindowSide) + "] pixels");
    return static_cast<int>(value);
  };
  const std::size_t x = text.find('x');
  if (x == std::string::npos) throw Error("--size '" + text + "': expected WIDTHxHEIGHT in pixels, e.g. 1280x800");
  const std::string_view all(text);
  const int width = side(all.substr(0, x)), height = side(all.substr(x + 1));
  return {width, height};
}

// Builds the settings from the arguments and checks every option that does not
// need the character. Output paths are checked here, before any rendering.
gui::ViewerSettings parseSettings(const cli::Arguments& args) {
  if (args.positional().size() > 1) throw Error("expected at most one character folder (DIR), got several");
  gui::ViewerSettings settings;
  settings.dataset = args.positional().empty() ? QString(SKINNING_SOURCE_DATA_DIR "/default")
                                               : QString::fromStdString(args.positional()[0]);
  settings.handles = {args.value("handles", "file"), args.all("handles-param")};
  settings.solver = {args.value("solver", "harmonic"), args.all("solver-param")};
  settings.deformer = {args.value("deformer", "lbs"), args.all("param")};
  if (auto compare = args.value("compare")) settings.compare = MethodChoice{*compare, args.all("compare-param")};

  const std::string color = args.value("color", "shading");
  if (std::find(kColorModes.begin(), kColorModes.end(), color) == kColorModes.end())
    throw Error("--color '" + color + "': expected one of shading|handles|handle|weights|bones");
  settings.colorMode = QString::fromStdString(color);

  if (args.has("duration")) {
    settings.duration = args.number("duration", 0.0);
    if (!(settings.duration >= gui::kMinDuration && settings.duration <= gui::kMaxDuration))
      throw Error("--duration " + formatNumber(settings.duration) + " is outside [" + formatNumber(gui::kMinDuration) +
                  ", " + formatNumber(gui::kMaxDuration) + "] s");
  }
  settings.time = args.number("time", 0.0);  // checked against the duration with the character
  settings.yaw = args.number("yaw", 0.0);
  settings.pitch = args.number("pitch", 10.0);
  if (settings.pitch < -kMaxPitch || settings.pitch > kMaxPitch)
    throw Error("--pitch " + formatNumber(settings.pitch) + " is outside [-89, 89] degrees");
  settings.showSkeleton = !args.has("no-skeleton");
  settings.showMesh = !args.has("no-mesh");
  settings.staticMesh = QString::fromStdString(args.value("obj", ""));
  settings.animation = args.value("animation", "all");
  if (auto size = args.value("size")) parseSize(*size);
  args.integer("frames", 48, 2, kMaxFrames);
  if (args.has("frames") && !args.has("record")) throw Error("--frames is only used with --record FILE.gif");
  if (auto screenshot = args.value("screenshot")) io::checkWritableFile(*screenshot);
  if (auto record = args.value("record")) io::checkWritableFile(*record);
  if (args.has("screenshot") && args.has("record") && *args.value("screenshot") == *args.value("record"))
    throw Error("--screenshot and --record name the same file");
  return settings;
}

// Loads the character and checks the options that depend on it (--bone, --time).
void checkAgainstCharacter(const cli::Arguments& args, gui::ViewerSettings& settings, const Registry& registry) {
  settings.character = std::make_shared<Character>(
      loadCharacter(registry, settings.dataset.toStdString(), settings.animation));
  const Character& c = *settings.character;
  if (!args.has("handles")) settings.handles.name = defaultHandleSelector(c);
  const int bones = c.skeleton.boneCount();
  if (bones < 1) throw Error(settings.dataset.toStdString() + ": the character has no bones");
  settings.bone = static_cast<int>(args.integer("bone", 0, 0, bones - 1));
  const double D = gui::MainWindow::initialDuration(c, settings.duration);
  if (settings.time < 0 || settings.time > D)
    throw Error("--time " + formatNumber(settings.time) + " is outside the animation, which lasts [0, " +
                formatNumber(D) + "] s");
}

// The image encoded as PNG, in memory.
std::string encodePng(const QImage& image, const std::string& path) {
  QByteArray bytes;
  QBuffer buffer(&bytes);
  if (!buffer.open(QIODevice::WriteOnly) || !image.save(&buffer, "PNG"))
    throw Error(path + ": cannot encode the " + std::to_string(image.width()) + " x " + std::to_string(image.height()) +
                " image as PNG");
  return std::string(bytes.constData(), static_cast<std::size_t>(bytes.size()));
}

// Throws if the window reported an error while rendering (a deformer that failed).
void checkFrame(const gui::MainWindow& window, const QImage& image, double t) {
  if (!window.lastError().isEmpty())
    throw Error("rendering t = " + formatNumber(t) + " s failed: " + window.lastError().toStdString());
  if (image.isNull()) throw Error("rendering t = " + formatNumber(t) + " s gave no image");
}

int run(const cli::Arguments& args, PluginManager& plugins, char* program) {
  gui::ViewerSettings settings = parseSettings(args);
  plugins.loadDefaultPaths();  // character readers are plugins too
  checkAgainstCharacter(args, settings, plugins.registry());
  const auto screenshot = args.value("screenshot");
  const auto record = args.value("record");

  QSurfaceFormat format;
  format.setVersion(3, 3);
  format.setProfile(QSurfaceFormat::CoreProfile);
  format.setDepthBufferSize(24);
  format.setSamples(4);
  QSurfaceFormat::setDefaultFormat(format);
  // Every argument is the viewer's (parsed above); Qt gets none of them (set the
  // platform with QT_QPA_PLATFORM).
  int qtArgc = 1;
  char* qtArgv[] = {program, nullptr};
  QApplication app(qtArgc, qtArgv);

  gui::MainWindow window(plugins, settings);
  if (auto size = args.value("size")) window.resize(parseSize(*size));
  window.show();
  if (!screenshot && !record) return app.exec();

  if (!window.waitUntilReady()) {
    // The first frame is drawn as soon as the methods are set up: it may fail too.
    const std::string what =
        window.frameFailed() ? "rendering the first frame failed: " : "setting up the methods failed: ";
    throw Error(what + window.lastError().toStdString());
  }
  if (screenshot) {
    const QImage image = window.renderAt(settings.time);
    checkFrame(window, image, settings.time);
    io::writeFileAtomically(*screenshot, encodePng(image, *screenshot));
    std::cout << "wrote " << *screenshot << " (" << image.width() << "x" << image.height() << ")\n";
  }
  if (record) {
    const long long frames = args.integer("frames", 48, 2, kMaxFrames);
    const double D = window.duration();
    const QImage first = window.renderAt(0.0);
    checkFrame(window, first, 0.0);
    const int w = first.width() / 2 * 2, h = first.height() / 2 * 2;
    // Frames span the whole duration, so the GIF plays in real time.
    gui::GifWriter gif(QString::fromStdString(*record), w, h, static_cast<double>(frames - 1) / D);
    gif.add(first);
    for (long long i = 1; i < frames; ++i) {
      const double t = D * static_cast<double>(i) / static_cast<double>(frames - 1);
      const QImage frame = window.renderAt(t);
      checkFrame(window, frame, t);
      gif.add(frame);
    }
    gif.close();  // the only write: all or nothing
    std::cout << "wrote " << *record << " (" << frames << " frames over " << D << " s, " << w << "x" << h << ")\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Exceeding a file-size limit (ulimit -f) is a failed write, not a killed process.
  std::signal(SIGXFSZ, SIG_IGN);
  // The plugins outlive the window and every exception (its code may live in a
  // plugin library, which the manager's destructor unloads).
  PluginManager plugins;
  try {
    const cli::Arguments args(
        argc, argv, 1,
        {"handles", "solver", "deformer", "compare", "param", "compare-param", "handles-param", "solver-param", "color",
         "bone", "duration", "time", "yaw", "pitch", "size", "screenshot", "record", "frames", "obj", "animation"},
        {"no-skeleton", "no-mesh"});
    if (args.helpRequested()) {
      std::cout << kUsage;
      std::cout.flush();
      return std::cout ? 0 : 1;
    }
    return run(args, plugins, argv[0]);
  } catch (...) {
    std::cout.flush();
    std::cerr << "skinning-viewer: error: " << currentExceptionMessage() << '\n';
    return 1;
  }
}
