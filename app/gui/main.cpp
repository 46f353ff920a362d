// skinning-viewer: the Qt host. Interactive by default; with --screenshot or
// --record it renders figures and animations without user interaction (run it
// under xvfb-run where there is no display). kUsage below lists the options.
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
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include "../cli/arguments.h"
#include "character_surface.h"
#include "gif_writer.h"
#include "image_output.h"
#include "main_window.h"
#include "references.h"
#include "skinning/error.h"
#include "skinning/io/number_parsing.h"
#include "skinning/io/output_file.h"
#include "skinning/keyed_clip.h"
#include "skinning/method_text.h"
#include "skinning/parallel.h"
#include "value_export.h"

using namespace skinning;

namespace {

constexpr int kMinWindowSide = 64, kMaxWindowSide = 8192;
constexpr long long kMaxFrames = 10000;
constexpr double kMaxPitch = 89.0;

constexpr const char* kUsage =
    "usage: skinning-viewer [DIR|MODEL] [--animation N|NAME|all] [--experiment FILE.json [--methods 1,3]]\n"
    "       [--handles NAME] [--solver NAME] [--deformer NAME] [--compare NAME]\n"
    "       [--param k=v] [--compare-param k=v] [--handles-param k=v] [--solver-param k=v]\n"
    "       [--view [deformer=M][,handles=M][,solver=M][,reference=R][,skeleton=S]] (repeatable: up to 4 views;\n"
    "        M: NAME or NAME(k=v,...); S: full|thin|translucent|none, that view's skeleton)\n"
    "       [--color shading|handles|handle|weights|bones|difference|area|edges|influences|signed|\n"
    "        weight-difference|weight-difference-all|texture|checker]\n"
    "       [--checker-scale N (squares per UV unit, 1 to 1024; default 16)]\n"
    "       [--reference R] [--truth-sequence FOLDER] [--range LO:HI] [--overlay] [--bone K]\n"
    "       [--pose animation|rest|stress|clip|example:N] [--twist DEG] [--bend DEG] [--side DEG]\n"
    "       [--pose-bone K:TWIST,BEND,SIDE (repeatable)] [--gizmo auto|on|off]\n"
    "       [--key T:K:TWIST,BEND,SIDE (repeatable)] [--clip FILE.glb|DIR/pose.dmat] [--save-clip "
    "FILE.glb|DIR/pose.dmat]\n"
    "       [--skeleton thin|full|translucent|none] [--no-skeleton] [--skeleton-behind] "
    "[--bone-labels|--no-bone-labels]\n"
    "       [--no-mesh] [--wireframe] [--flat]\n"
    "       [--slice [--slice-at T] [--slice-tilt A,B]]\n"
    "       [--duration D] [--time T] [--yaw DEG] [--pitch DEG] [--distance D] [--target X,Y,Z] [--zoom Z] [--ortho]\n"
    "       [--threads N (default: every core)]\n"
    "       [--size WxH] [--obj FILE.obj (shown instead of the deformation)] [--truth FILE.obj]\n"
    "       [--screenshot FILE.png [--window] | --record FILE.gif|FILE.mp4 [--frames N]]\n"
    "       [--metrics all|NAME,NAME,... (volume,rms,max,twist,self-intersections,area,edges)]\n"
    "       [--metrics-samples N] [--metrics-csv FILE.csv] [--metrics-plot FILE.png]\n"
    "       [--export-values FILE.csv|FILE.ply]\n"
    "\n"
    "DIR: a character folder (default: the project's data/default). --bone K in [0, bones - 1];\n"
    "--duration D in [0.1, 600] s (default: the animation's); --time T in [0, D]; --pitch in [-89, 89];\n"
    "--size WxH: the picture in pixels (views side by side), 64 to 8192 a side; --frames N in [2, 10000]\n"
    "(default 48). --twist/--bend/--side rotate bone --bone about its own axes (degrees), on top of the pose.\n"
    "--experiment loads an experiment file (docs/experiments.md: one saved by the viewer, File > Save\n"
    "experiment, or by skinning evaluate); its methods are the views, at most 4: --methods 1,3 picks some\n"
    "(1-based). Only --methods, --screenshot, --record, --frames, --size, --metrics-csv and --metrics-plot\n"
    "may be given with it. With --screenshot or --record the viewer renders and exits\n"
    "(under xvfb-run without a display); .mp4 needs ffmpeg. --window: the screenshot shows the whole window\n"
    "(controls included) at --size. --skeleton: thin and translucent, translucent at full size, or full (default:\n"
    "thin in comparisons,\n"
    "i.e. --color difference or several views; --no-skeleton is --skeleton none). Bone numbers are drawn in the\n"
    "handles and bones modes unless --no-bone-labels; --bone-labels draws them in every mode.\n"
    "--slice: a plane across bone --bone at T in [0, 1] from its head (the joint, default 0) to its tail,\n"
    "tilted by A and B degrees in [-89, 89] (default 0,0), moving with the bone: every view's section\n"
    "outline, and an inset with the section areas (% of rest) and the twist collapse.\n"
    "--metrics: the metrics panel under the views plots these over the whole animation, one curve per view;\n"
    "--metrics-samples N in [2, 10000] (default: every reference frame; 60 for clips and the stress test).\n"
    "--metrics-csv / --metrics-plot write them (all metrics unless --metrics names some) and exit.\n"
    "R, what a view is compared with (difference, signed, weight-difference modes): view1 (default: every view\n"
    "vs view 1), truth (the example shape at an example pose, else --truth), rest, viewK, exampleN, sequence\n"
    "(frame round(t / D * (L - 1)) of the L OBJ files of --truth-sequence, in name order) or skin (the file's\n"
    "own linear blend skinning). --reference sets every view's (view K itself keeps the default when R is viewK),\n"
    "--view ...,reference=R one view's. --export-values writes the values the colors show, for every view, at\n"
    "--time: one CSV column per view, or FILE_view1.ply, FILE_view2.ply, ... (then exits, as --screenshot).\n"
    "--pose-bone K:T,B,S poses bone K by hand (twist, bend, side degrees), once per bone; --gizmo: the rotation\n"
    "gizmo of the selected bone (auto: on screen only; on: in pictures too). --key T:K:T,B,S keys bone K at time T\n"
    "(several --key at one T make one key); --clip loads keys from a glTF clip or a course clip (pose.dmat with\n"
    "times.dmat beside it); --pose clip plays the keys. --save-clip writes the keys as glTF (view 1's rig; its\n"
    "deformer must export as a skinned rig) or as DIR/pose.dmat + times.dmat, then exits (after any picture).\n";

std::string formatNumber(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

// Times in messages read back to the same double (as the CLI's).
std::string formatTime(double seconds) { return io::exactText(seconds); }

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

// One --view SPEC: [deformer=M][,handles=M][,solver=M], each M a method with
// optional parameters, name(key=value,...) (skinning/method_text.h); unnamed
// steps are those of the first view.
// reference=R sets that view's reference (references.h) in `reference`;
// skeleton=S sets that view's skeleton style (gui::kViewSkeletonStyles) in *skeleton.
gui::ViewSpec parseView(const std::string& text, const gui::ViewSpec& first, QString& reference, QString* skeleton) {
  gui::ViewSpec spec = first;
  bool any = false;
  for (const std::string& part : splitOutsideParentheses(text)) {
    const auto eq = part.find('=');
    const std::string k = part.substr(0, eq), v = eq == std::string::npos ? "" : part.substr(eq + 1);
    if (eq == std::string::npos || v.empty())
      throw Error("--view '" + text +
                  "': expected deformer=NAME[,handles=NAME][,solver=NAME][,reference=R][,skeleton=STYLE]");
    if (k == "reference") {
      const auto choice = gui::parseReference(QString::fromStdString(v));
      if (!choice || choice->kind == gui::ReferenceChoice::Kind::Default)
        throw Error("--view '" + text + "': reference '" + v +
                    "': expected rest, viewK, exampleN, truth, sequence or skin");
      reference = gui::referenceText(*choice);
      continue;
    }
    if (k == "skeleton") {
      const QString style = QString::fromStdString(v);
      if (style == "default" || !gui::kViewSkeletonStyles.contains(style))
        throw Error("--view '" + text + "': skeleton=" + v + ": expected full, thin, translucent or none");
      *skeleton = style;
      continue;
    }
    MethodChoice method;
    try {
      method = parseMethod(v);
    } catch (const Error& e) {
      throw Error("--view '" + text + "': " + e.what());
    }
    if (k == "deformer") {
      spec.deformer = method;
    } else if (k == "handles") {
      spec.handles = method;
    } else if (k == "solver") {
      spec.solver = method;
    } else {
      throw Error("--view '" + text + "': unknown key '" + k + "' (deformer, handles, solver, reference, skeleton)");
    }
    any = true;
  }
  if (!any && reference.isEmpty())
    throw Error("--view '" + text + "': name a deformer, handles, solver or reference (deformer=NAME)");
  return spec;
}

// "K:TWIST,BEND,SIDE" of --pose-bone and --key: bone K in [0, bones - 1], angles in [-360, 360] degrees.
// Messages quote `whole`, the option's value (--key's starts with the time).
std::pair<int, BoneRotation> parseBoneAngles(const std::string& option, const std::string& text, int bones,
                                             const std::string& whole) {
  const std::string form = "--" + option + " '" + whole + "': expected " + (option == "key" ? "T:" : "") +
                           "K:TWIST,BEND,SIDE (" + (option == "key" ? "seconds, " : "") + "bone, degrees)";
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw Error(form);
  long long bone = 0;
  double angles[3] = {0, 0, 0};
  if (io::parseInteger(text.substr(0, colon), bone) != io::NumberStatus::Ok) throw Error(form);
  std::string rest = text.substr(colon + 1);
  for (int i = 0; i < 3; ++i) {
    const auto comma = rest.find(',');
    if ((i < 2) != (comma != std::string::npos) ||
        io::parseDouble(rest.substr(0, comma), angles[i]) != io::NumberStatus::Ok)
      throw Error(form);
    if (angles[i] < -360 || angles[i] > 360)
      throw Error("--" + option + " " + whole + ": " + formatNumber(angles[i]) + " is outside [-360, 360] degrees");
    rest = comma == std::string::npos ? std::string() : rest.substr(comma + 1);
  }
  if (bone < 0 || bone >= bones)
    throw Error("--" + option + " " + whole + ": bone " + std::to_string(bone) + " does not exist (the character has " +
                std::to_string(bones) + " bones)");
  return {static_cast<int>(bone), BoneRotation{angles[0], angles[1], angles[2]}};
}

double parseAngle(const cli::Arguments& args, const std::string& option) {
  const double degrees = args.number(option, 0.0);
  if (degrees < -360 || degrees > 360)
    throw Error("--" + option + " " + formatNumber(degrees) + " is outside [-360, 360] degrees");
  return degrees;
}

// --slice, --slice-at T, --slice-tilt A,B (slice_plane.h).
void parseSlice(const cli::Arguments& args, gui::SliceSettings& slice) {
  slice.on = args.has("slice");
  if (!slice.on && (args.has("slice-at") || args.has("slice-tilt")))
    throw Error(std::string("--") + (args.has("slice-at") ? "slice-at" : "slice-tilt") + " needs --slice");
  if (args.has("slice-at")) {
    slice.at = args.number("slice-at", 0.0);
    if (!(slice.at >= 0 && slice.at <= 1))
      throw Error("--slice-at " + formatNumber(slice.at) + " is outside [0, 1] (0: the bone's head, 1: its tail)");
  }
  if (auto tilt = args.value("slice-tilt")) {
    std::stringstream in(*tilt);
    char comma = 0;
    if (!(in >> slice.tiltA >> comma >> slice.tiltB) || comma != ',' || !(in >> std::ws).eof() ||
        !std::isfinite(slice.tiltA) || !std::isfinite(slice.tiltB))
      throw Error("--slice-tilt '" + *tilt + "': expected A,B in degrees, e.g. 20,0");
    if (std::abs(slice.tiltA) > gui::kMaxSliceTilt || std::abs(slice.tiltB) > gui::kMaxSliceTilt)
      throw Error("--slice-tilt " + *tilt + ": each angle must lie in [-89, 89] degrees");
  }
}

// Options that describe the picture; --experiment replaces them all.
const std::vector<std::string> kStateOptions = {"handles",        "solver",
                                                "deformer",       "compare",
                                                "param",          "compare-param",
                                                "handles-param",  "solver-param",
                                                "view",           "color",
                                                "reference",      "range",
                                                "overlay",        "bone",
                                                "pose",           "twist",
                                                "bend",           "side",
                                                "no-skeleton",    "skeleton-behind",
                                                "no-mesh",        "wireframe",
                                                "flat",           "duration",
                                                "time",           "yaw",
                                                "pitch",          "distance",
                                                "target",         "zoom",
                                                "ortho",          "obj",
                                                "truth",          "animation",
                                                "skeleton",       "bone-labels",
                                                "no-bone-labels", "slice",
                                                "slice-at",       "slice-tilt",
                                                "metrics",        "metrics-samples",
                                                "truth-sequence", "checker-scale",
                                                "pose-bone",      "key",
                                                "clip",           "gizmo"};

// --metrics LIST: "all" or metric keys separated by commas (metrics_timeline.h).
QStringList parseMetrics(const std::string& text) {
  QStringList keys, known;
  for (const auto& info : gui::timelineMetrics()) known << info.key;
  if (text == "all") return known;
  for (const QString& key : QString::fromStdString(text).split(',')) {
    if (!gui::parseTimelineMetric(key.trimmed().toStdString()))
      throw Error("--metrics '" + text + "': '" + key.trimmed().toStdString() + "' is not a metric (all, " +
                  known.join(", ").toStdString() + ")");
    if (!keys.contains(key.trimmed())) keys << key.trimmed();
  }
  return keys;
}

// Builds the settings from the arguments and checks every option that does not
// need the character. Output paths are checked here, before any rendering.
gui::ViewerSettings parseSettings(const cli::Arguments& args) {
  if (args.positional().size() > 1) throw Error("expected at most one character folder (DIR), got several");
  gui::ViewerSettings settings;
  if (auto experiment = args.value("experiment")) {
    for (const auto& option : kStateOptions)
      if (args.has(option))
        throw Error("--" + option + " cannot be combined with --experiment (the file gives the state)");
    std::vector<int> methods;
    if (auto picked = args.value("methods")) {
      std::stringstream list(*picked);
      for (std::string item; std::getline(list, item, ',');) {
        try {
          std::size_t used = 0;
          methods.push_back(std::stoi(item, &used));
          if (used != item.size()) throw Error("");
        } catch (...) {
          throw Error("--methods '" + *picked + "': expected method numbers from 1, separated by commas (1,3)");
        }
      }
    }
    settings = gui::readExperiment(QString::fromStdString(*experiment), methods);
    if (!args.positional().empty()) settings.dataset = QString::fromStdString(args.positional()[0]);
    if (settings.dataset.isEmpty()) settings.dataset = QString::fromStdString(defaultCharacterPath().string());
  } else {
    if (args.has("methods")) throw Error("--methods picks the methods of an --experiment file; give --experiment");
    settings.dataset = args.positional().empty() ? QString::fromStdString(defaultCharacterPath().string())
                                                 : QString::fromStdString(args.positional()[0]);
    // An empty handle selector name: the character's default (checkAgainstCharacter).
    gui::ViewSpec first{{args.value("handles", ""), args.all("handles-param")},
                        {args.value("solver", ""), args.all("solver-param")},
                        {args.value("deformer", ""), args.all("param")}};
    settings.views = {first};
    if (auto compare = args.value("compare")) {
      gui::ViewSpec second = first;
      second.deformer = MethodChoice{*compare, args.all("compare-param")};
      settings.views.push_back(second);
    }
    std::vector<QString> ownReferences(settings.views.size());
    settings.viewSkeletonStyles.assign(settings.views.size(), "default");
    for (const auto& spec : args.all("view")) {
      ownReferences.emplace_back();
      QString skeleton = "default";
      settings.views.push_back(parseView(spec, first, ownReferences.back(), &skeleton));
      settings.viewSkeletonStyles.push_back(skeleton);
    }
    if (static_cast<int>(settings.views.size()) > gui::kMaxViews)
      throw Error("at most " + std::to_string(gui::kMaxViews) + " views (--compare and --view), got " +
                  std::to_string(settings.views.size()));
    // --reference: the legacy choices view1 and truth for every view, or one reference for all.
    const std::string reference = args.value("reference", "view1");
    settings.reference = reference == "truth" ? "truth" : "view 1";
    QString all;
    if (reference != "view1" && reference != "truth") {
      const auto choice = gui::parseReference(QString::fromStdString(reference));
      if (!choice || choice->kind == gui::ReferenceChoice::Kind::Default)
        throw Error("--reference '" + reference + "': expected view1, truth, rest, viewK, exampleN, sequence or skin");
      all = gui::referenceText(*choice);
    }
    settings.viewReferences.clear();
    for (std::size_t i = 0; i < settings.views.size(); ++i) {
      const QString own = ownReferences[i];
      const bool isSelf = all == QString("view %1").arg(i + 1);
      settings.viewReferences.push_back(!own.isEmpty() ? own : (isSelf ? QString() : all));
    }
    settings.truthSequence = QString::fromStdString(args.value("truth-sequence", ""));

    const std::string color = args.value("color", "shading");
    if (!gui::parseColorMode(QString::fromStdString(color)))
      throw Error("--color '" + color + "': expected one of " + gui::colorModeNames().join("|").toStdString());
    settings.colorMode = QString::fromStdString(color);
    if (args.has("checker-scale")) {
      if (color != "checker") throw Error("--checker-scale is only used with --color checker");
      settings.checkerScale = static_cast<int>(args.integer("checker-scale", 16, 1, 1024));
    }
    if (auto range = args.value("range")) {
      const auto colon = range->find(':');
      double lo = 0, hi = 0;
      try {
        if (colon == std::string::npos) throw Error("");
        lo = std::stod(range->substr(0, colon));
        hi = std::stod(range->substr(colon + 1));
      } catch (...) {
        throw Error("--range '" + *range + "': expected LO:HI, e.g. 0:0.05");
      }
      if (!(hi > lo)) throw Error("--range " + *range + ": HI must be larger than LO");
      settings.fixedRange = true;
      settings.rangeLo = lo;
      settings.rangeHi = hi;
    }
    settings.overlay = args.has("overlay");
    if (settings.overlay && settings.views.size() < 2) throw Error("--overlay needs two views (--compare or --view)");

    if (args.has("duration")) {
      settings.duration = args.number("duration", 0.0);
      if (!(settings.duration >= gui::kMinDuration && settings.duration <= gui::kMaxDuration))
        throw Error("--duration " + formatNumber(settings.duration) + " is outside [" +
                    formatNumber(gui::kMinDuration) + ", " + formatNumber(gui::kMaxDuration) + "] s");
    }
    settings.time = args.number("time", 0.0);  // checked against the duration with the character
    const std::string pose = args.value("pose", "animation");
    if (pose.rfind("example:", 0) == 0) {
      settings.poseSource = "example";
      try {
        std::size_t used = 0;
        const long long n = std::stoll(pose.substr(8), &used);
        if (used != pose.size() - 8 || n < 0 || n > 1000000) throw Error("");
        settings.example = static_cast<int>(n);
      } catch (...) {
        throw Error("--pose '" + pose + "': expected example:N with N a non-negative integer");
      }
    } else if (pose == "animation" || pose == "rest" || pose == "stress" || pose == "clip") {
      settings.poseSource = QString::fromStdString(pose);
    } else {
      throw Error("--pose '" + pose + "': expected animation, rest, stress, clip or example:N");
    }
    if (auto gizmo = args.value("gizmo")) {
      if (!gui::kGizmoChoices.contains(QString::fromStdString(*gizmo)))
        throw Error("--gizmo '" + *gizmo + "': expected auto, on or off");
      settings.gizmo = QString::fromStdString(*gizmo);
    }
    settings.yaw = args.number("yaw", 0.0);
    settings.pitch = args.number("pitch", 10.0);
    if (settings.pitch < -kMaxPitch || settings.pitch > kMaxPitch)
      throw Error("--pitch " + formatNumber(settings.pitch) + " is outside [-89, 89] degrees");
    settings.orthographic = args.has("ortho");
    if (args.has("zoom")) {
      settings.zoom = args.number("zoom", 1.0);
      if (!(settings.zoom >= 1e-3 && settings.zoom <= 1e3)) throw Error("--zoom must lie in [0.001, 1000]");
    }
    if (args.has("target") || args.has("distance")) {
      gui::CameraState camera;
      camera.yaw = settings.yaw;
      camera.pitch = settings.pitch;
      camera.orthographic = settings.orthographic;
      camera.distance = 0;  // framed, unless given
      if (auto target = args.value("target")) {
        std::stringstream in(*target);
        char c1 = 0, c2 = 0;
        if (!(in >> camera.center.x() >> c1 >> camera.center.y() >> c2 >> camera.center.z()) || c1 != ',' ||
            c2 != ',' || !(in >> std::ws).eof() || !camera.center.allFinite())
          throw Error("--target '" + *target + "': expected X,Y,Z");
      } else {
        camera.center = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // framed
      }
      if (args.has("distance")) {
        camera.distance = args.number("distance", 0.0);
        if (!(camera.distance > 0)) throw Error("--distance must be positive");
      }
      settings.camera = camera;
    }
    settings.showSkeleton = !args.has("no-skeleton");
    if (auto style = args.value("skeleton")) {
      if (*style == "none") {
        settings.showSkeleton = false;
      } else if (*style == "thin" || *style == "full" || *style == "translucent") {
        if (args.has("no-skeleton")) throw Error("--skeleton " + *style + " contradicts --no-skeleton");
        settings.skeletonStyle = QString::fromStdString(*style);
      } else {
        throw Error("--skeleton '" + *style + "': expected thin, full, translucent or none");
      }
    }
    if (args.has("bone-labels") && args.has("no-bone-labels"))
      throw Error("--bone-labels and --no-bone-labels contradict each other");
    if (args.has("bone-labels")) settings.boneLabels = "on";
    if (args.has("no-bone-labels")) settings.boneLabels = "off";
    settings.showMesh = !args.has("no-mesh");
    settings.render.wireframe = args.has("wireframe");
    settings.render.flat = args.has("flat");
    settings.render.skeletonOnTop = !args.has("skeleton-behind");
    settings.staticMesh = QString::fromStdString(args.value("obj", ""));
    settings.truthMesh = QString::fromStdString(args.value("truth", ""));
    settings.animation = args.value("animation", "");
    parseSlice(args, settings.slice);
    if (auto metrics = args.value("metrics")) settings.metrics = parseMetrics(*metrics);
    if (args.has("metrics-samples"))
      settings.metricsSamples = static_cast<int>(args.integer("metrics-samples", 0, 2, gui::kMaxMetricsSamples));
  }
  // The metrics outputs write every metric unless some are chosen.
  if ((args.has("metrics-csv") || args.has("metrics-plot")) && settings.metrics.isEmpty())
    settings.metrics = parseMetrics("all");
  if (auto csv = args.value("metrics-csv")) io::checkWritableFile(*csv);
  if (auto plot = args.value("metrics-plot")) {
    if (std::filesystem::path(*plot).extension() != ".png")
      throw Error("--metrics-plot " + *plot + ": expected a .png file");
    io::checkWritableFile(*plot);
  }
  {
    std::vector<std::string> outputs;
    for (const char* option : {"screenshot", "record", "metrics-csv", "metrics-plot", "export-values", "save-clip"})
      if (auto path = args.value(option)) outputs.push_back(*path);
    for (std::size_t i = 0; i < outputs.size(); ++i)
      for (std::size_t j = i + 1; j < outputs.size(); ++j)
        if (outputs[i] == outputs[j]) throw Error("two outputs name the same file " + outputs[i]);
  }
  if (auto size = args.value("size")) parseSize(*size);
  args.integer("frames", 48, 2, kMaxFrames);
  if (args.has("frames") && !args.has("record")) throw Error("--frames is only used with --record FILE.gif|FILE.mp4");
  if (auto screenshot = args.value("screenshot")) io::checkWritableFile(*screenshot);
  if (auto record = args.value("record")) {
    const std::string extension = std::filesystem::path(*record).extension().string();
    if (extension != ".gif" && extension != ".mp4")
      throw Error("--record " + *record + ": expected a .gif or .mp4 file");
    io::checkWritableFile(*record);
  }
  if (auto values = args.value("export-values")) gui::checkValuesPath(*values);
  return settings;
}

// Loads the character and checks the options that depend on it (--bone, --time).
void checkAgainstCharacter(const cli::Arguments& args, gui::ViewerSettings& settings, const Registry& registry) {
  settings.character =
      std::make_shared<Character>(loadCharacter(registry, settings.dataset.toStdString(), settings.animation));
  const Character& c = *settings.character;
  const bool experiment = args.has("experiment");
  const int bones = c.skeleton.boneCount();
  if (bones < 1) throw Error(settings.dataset.toStdString() + ": the character has no bones");
  if (experiment) {
    if (settings.bone >= bones)
      throw Error(*args.value("experiment") + ": \"color.bone\" " + std::to_string(settings.bone) +
                  " does not exist (the character has " + std::to_string(bones) + " bones)");
  } else {
    settings.bone = static_cast<int>(args.integer("bone", 0, 0, bones - 1));
    settings.boneRotations.assign(static_cast<std::size_t>(bones), BoneRotation{});
    std::vector<bool> posed(static_cast<std::size_t>(bones), false);
    if (args.has("twist") || args.has("bend") || args.has("side")) {
      settings.boneRotations[static_cast<std::size_t>(settings.bone)] =
          BoneRotation{parseAngle(args, "twist"), parseAngle(args, "bend"), parseAngle(args, "side")};
      posed[static_cast<std::size_t>(settings.bone)] = true;
    }
    for (const std::string& text : args.all("pose-bone")) {
      const auto [bone, rotation] = parseBoneAngles("pose-bone", text, bones, text);
      if (posed[static_cast<std::size_t>(bone)])
        throw Error("--pose-bone " + text + ": bone " + std::to_string(bone) +
                    " is posed twice (--pose-bone, or --bone with --twist/--bend/--side)");
      posed[static_cast<std::size_t>(bone)] = true;
      settings.boneRotations[static_cast<std::size_t>(bone)] = rotation;
    }
    if (args.has("clip") && args.has("key")) throw Error("--clip and --key both give the keys; use one");
    if (auto clip = args.value("clip")) settings.keys = readKeyedClip(registry, c.skeleton, *clip).keys();
    const double D = gui::MainWindow::initialDuration(c, settings.duration);
    for (const std::string& text : args.all("key")) {
      // T:K:TWIST,BEND,SIDE; keys at one time are one key.
      const auto colon = text.find(':');
      double t = 0;
      if (colon == std::string::npos || io::parseDouble(text.substr(0, colon), t) != io::NumberStatus::Ok)
        throw Error("--key '" + text + "': expected T:K:TWIST,BEND,SIDE (seconds, bone, degrees)");
      if (t < 0 || t > D)
        throw Error("--key " + text + ": time " + formatTime(t) + " is outside the animation, which lasts [0, " +
                    formatTime(D) + "] s");
      const auto [bone, rotation] = parseBoneAngles("key", text.substr(colon + 1), bones, text);
      auto key =
          std::find_if(settings.keys.begin(), settings.keys.end(), [&](const PoseKey& k) { return k.time == t; });
      if (key == settings.keys.end())
        key = settings.keys.insert(settings.keys.end(),
                                   PoseKey{t, std::vector<BoneRotation>(static_cast<std::size_t>(bones))});
      if (!key->bones[static_cast<std::size_t>(bone)].isIdentity())
        throw Error("--key " + text + ": bone " + std::to_string(bone) + " is keyed twice at t = " + formatTime(t));
      key->bones[static_cast<std::size_t>(bone)] = rotation;
    }
  }
  if (experiment)
    for (const PoseKey& key : settings.keys)
      if (static_cast<int>(key.bones.size()) > bones)
        for (std::size_t b = static_cast<std::size_t>(bones); b < key.bones.size(); ++b)
          if (!key.bones[b].isIdentity())
            throw Error(*args.value("experiment") + ": \"clip\" key at t = " + formatTime(key.time) + " poses bone " +
                        std::to_string(b) + ", which does not exist (the character has " + std::to_string(bones) +
                        " bones)");
  if (auto save = args.value("save-clip")) {
    if (settings.keys.empty()) throw Error("--save-clip " + *save + ": there are no keys (give --key or --clip)");
    if (isCharacterFile(*save)) {
      writerFor(registry, *save);
      io::checkWritableFile(*save);
    } else {
      checkKeyedClipFolder(keyedClipFolder(*save));
    }
  }
  if (settings.poseSource == "example" && settings.example >= static_cast<int>(c.examples.size()))
    throw Error("example " + std::to_string(settings.example) + " does not exist (the character has " +
                std::to_string(c.examples.size()) + " example poses)");
  // Each view's reference: the view itself, a missing view, an example out of range, a
  // truth sequence of the wrong vertex count (named by its file), no own weights.
  const bool hasTruth = !settings.truthMesh.isEmpty() || settings.poseSource == "example";
  bool hasSequence = false;
  if (!settings.truthSequence.isEmpty()) {
    try {
      hasSequence = !gui::readTruthSequence(settings.truthSequence, c.mesh.vertexCount()).empty();
    } catch (const Error& e) {
      throw Error(
          (experiment ? *args.value("experiment") + ": \"truth_sequence\": " : std::string("--truth-sequence: ")) +
          e.what());
    }
  }
  const int views = static_cast<int>(settings.views.size());
  for (int i = 0; i < static_cast<int>(settings.viewReferences.size()) && i < views; ++i) {
    const QString& text = settings.viewReferences[static_cast<std::size_t>(i)];
    const auto choice = gui::parseReference(text);
    const QString problem =
        choice ? gui::referenceProblem(*choice, i, views, c, hasTruth, hasSequence) : "names no reference";
    if (!problem.isEmpty())
      throw Error((experiment ? *args.value("experiment") + ": \"color.references\"[" + std::to_string(i) + "]"
                              : std::string("--reference/--view reference")) +
                  " '" + text.toStdString() + "' of view " + std::to_string(i + 1) + ": " + problem.toStdString());
  }
  // The texture and checker modes need the character's texture coordinates (and texture).
  if (const auto mode = gui::parseColorMode(settings.colorMode)) {
    const QString why = gui::unavailableReason(*mode, gui::characterSurface(c, settings.dataset));
    if (!why.isEmpty())
      throw Error((experiment ? *args.value("experiment") + ": \"color.mode\" " : std::string("--color ")) +
                  settings.colorMode.toStdString() + ": " + why.toStdString());
  }
  const double D = gui::MainWindow::initialDuration(c, settings.duration);
  if (settings.time < 0 || settings.time > D)
    throw Error((experiment ? *args.value("experiment") + ": \"pose.time\" " : std::string("--time ")) +
                formatTime(settings.time) + " is outside the animation, which lasts [0, " + formatTime(D) + "] s");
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
  const auto metricsCsv = args.value("metrics-csv");
  const auto metricsPlot = args.value("metrics-plot");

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
  const QSize size = args.value("size") ? parseSize(*args.value("size")) : QSize();
  if (args.has("window") && size.isValid()) window.resize(size);
  window.show();
  const auto values = args.value("export-values");
  const auto saveClip = args.value("save-clip");
  if (!screenshot && !record && !metricsCsv && !metricsPlot && !values && !saveClip) return app.exec();

  if (!window.waitUntilReady()) {
    // The first frame is drawn as soon as the methods are set up: it may fail too.
    const std::string what =
        window.frameFailed() ? "rendering the first frame failed: " : "setting up the methods failed: ";
    // From an experiment file: name it (its "views" set the methods up).
    const std::string source = args.has("experiment")
                                   ? " (the methods (views) of the experiment " + *args.value("experiment") + ")"
                                   : std::string();
    throw Error(what + window.lastError().toStdString() + source);
  }
  // The metrics over time, for their outputs and for a window screenshot that shows the panel.
  if (metricsCsv || metricsPlot || (screenshot && args.has("window") && !settings.metrics.isEmpty())) {
    if (!window.waitForMetrics())
      throw Error("computing the metrics over time failed: " + window.lastMetricsError().toStdString());
  }
  if (screenshot) {
    // A still picture: framed to the meshes it shows (a recording keeps the framing of the whole animation).
    window.renderAt(settings.time, QSize(64, 64));
    window.frameShownMeshes();
    QImage image = window.renderAt(settings.time, args.has("window") ? QSize() : size);
    if (args.has("window")) image = window.grabWindow();
    checkFrame(window, image, settings.time);
    gui::writePng(image, *screenshot);
    std::cout << "wrote " << *screenshot << " (" << image.width() << "x" << image.height() << ")\n";
  }
  if (metricsCsv) {
    window.writeMetricsCsv(QString::fromStdString(*metricsCsv));
    std::cout << "wrote " << *metricsCsv << " (" << window.metricsTimeline()->times.size() << " samples)\n";
  }
  if (metricsPlot) {
    window.seek(settings.time);
    const int rows = static_cast<int>(window.metricsPanel()->chosenMetrics().size());
    const QImage image = window.renderMetricsPanel(size.isValid() ? size : QSize(1000, 40 + 110 * rows));
    gui::writePng(image, *metricsPlot);
    std::cout << "wrote " << *metricsPlot << " (" << image.width() << "x" << image.height() << ")\n";
  }
  if (values) {
    // The values of the frame at --time, as a screenshot would show them.
    const QImage image = window.renderAt(settings.time, QSize(64, 64));
    checkFrame(window, image, settings.time);
    for (const auto& file : window.exportValues(QString::fromStdString(*values)))
      std::cout << "wrote " << file.string() << "\n";
  }
  if (record) {
    const long long frames = args.integer("frames", 48, 2, kMaxFrames);
    const double D = window.duration();
    // Frames span the whole duration, so the animation plays in real time.
    std::vector<QImage> images;
    for (long long i = 0; i < frames; ++i) {
      const double t = D * static_cast<double>(i) / static_cast<double>(frames - 1);
      images.push_back(window.renderAt(t, size));
      checkFrame(window, images.back(), t);
    }
    // N frames that together play D seconds (the first and the last pose both shown).
    const double fps = static_cast<double>(frames) / D;
    const int w = images.front().width() / 2 * 2, h = images.front().height() / 2 * 2;
    if (std::filesystem::path(*record).extension() == ".mp4") {
      gui::writeMp4(images, fps, *record);
    } else {
      gui::GifWriter gif(QString::fromStdString(*record), w, h, D, static_cast<int>(frames));
      for (const QImage& image : images) gif.add(image);
      gif.close();  // the only write: all or nothing
    }
    std::cout << "wrote " << *record << " (" << frames << " frames over " << D << " s, " << w << "x" << h << ")\n";
  }
  if (saveClip) {
    window.saveClip(QString::fromStdString(*saveClip));
    std::cout << "wrote the clip (" << window.keys().size() << " keys) to " << *saveClip << "\n";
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
    const cli::Arguments args(argc, argv, 1, {"handles",       "solver",        "deformer",
                                              "compare",       "param",         "compare-param",
                                              "handles-param", "solver-param",  "view",
                                              "color",         "reference",     "range",
                                              "bone",          "pose",          "twist",
                                              "bend",          "side",          "duration",
                                              "time",          "yaw",           "pitch",
                                              "distance",      "target",        "zoom",
                                              "size",          "screenshot",    "record",
                                              "frames",        "obj",           "truth",
                                              "animation",     "experiment",    "threads",
                                              "skeleton",      "methods",       "slice-at",
                                              "slice-tilt",    "metrics",       "metrics-samples",
                                              "metrics-csv",   "metrics-plot",  "truth-sequence",
                                              "export-values", "checker-scale", "pose-bone",
                                              "key",           "clip",          "save-clip",
                                              "gizmo"},
                              {"no-skeleton", "no-mesh", "overlay", "skeleton-behind", "wireframe", "flat", "ortho",
                               "window", "bone-labels", "no-bone-labels", "slice"});
    if (args.helpRequested()) {
      std::cout << kUsage;
      std::cout.flush();
      return std::cout ? 0 : 1;
    }
    if (args.has("threads")) setThreadCount(static_cast<int>(args.integer("threads", 0, 0, 1024)));
    return run(args, plugins, argv[0]);
  } catch (...) {
    std::cout.flush();
    std::cerr << "skinning-viewer: error: " << currentExceptionMessage() << '\n';
    return 1;
  }
}
