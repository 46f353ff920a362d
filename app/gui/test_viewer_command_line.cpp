// ViewerCommandLine.*: the real skinning-viewer binary, run as a child process
// (under Xvfb like the rest of test_viewer): option checking before the display
// is opened, headless errors, exact sizes, experiment files against flags, and
// checked, atomic writes of screenshots and recordings. Part of test_viewer
// (ctest viewer.command_line), whose main() puts the faulty test plugin on
// SKINNING_PLUGIN_PATH for the runs.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QImage>
#include <QSize>
#include <QString>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "csv_fields.h"
#include "experiment.h"
#include "plan_file.h"
#include "scratch_folder.h"
#include "test_viewer_support.h"

extern char** environ;

namespace fs = std::filesystem;
using skinning::test::ScratchFolder;  // readable by everyone, for unprivileged runs

// ---------------------------------------------------------------------------
// The skinning-viewer binary.

struct RunResult {
  int exitCode = -1;   // the exit status, or 128 + signal
  std::string output;  // stdout and stderr
};

struct RunOptions {
  bool withoutDisplay = false;                  // DISPLAY, WAYLAND_DISPLAY and QT_QPA_PLATFORM removed
  long long fileSizeLimit = -1;                 // RLIMIT_FSIZE in bytes (ulimit -f)
  bool unprivileged = false;                    // run as nobody if we are root (so permissions apply)
  std::string binary = SKINNING_VIEWER_BINARY;  // the program run
};

RunResult runViewer(const std::vector<std::string>& arguments, const RunOptions& options = {}) {
  std::vector<std::string> args = {options.binary};
  args.insert(args.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> environment;
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const std::string name = entry.substr(0, entry.find('='));
    if (options.withoutDisplay && (name == "DISPLAY" || name == "WAYLAND_DISPLAY" || name == "QT_QPA_PLATFORM"))
      continue;
    environment.push_back(entry);
  }
  std::vector<char*> envp;
  for (auto& e : environment) envp.push_back(e.data());
  envp.push_back(nullptr);

  int out[2];
  if (pipe(out) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec (the test has Qt threads).
    dup2(out[1], 1);
    dup2(out[1], 2);
    close(out[0]);
    close(out[1]);
    if (options.fileSizeLimit >= 0) {
      const rlimit limit{static_cast<rlim_t>(options.fileSizeLimit), static_cast<rlim_t>(options.fileSizeLimit)};
      setrlimit(RLIMIT_FSIZE, &limit);
    }
    if (options.unprivileged && geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(126);
    alarm(60);  // a hang fails the test instead of blocking it
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  close(out[1]);
  RunResult result;
  char buffer[4096];
  for (ssize_t n; (n = read(out[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    result.output.append(buffer, static_cast<std::size_t>(n));
  }
  close(out[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::string describe(const std::vector<std::string>& arguments, const RunResult& r) {
  std::string line = "skinning-viewer";
  for (const auto& a : arguments) line += " " + a;
  return line + "\nexit " + std::to_string(r.exitCode) + ", output:\n" + r.output;
}

// Names of the files in a folder (to find left-over temporaries).
std::vector<std::string> fileNames(const ScratchFolder& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.path())) names.push_back(entry.path().filename().string());
  return names;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const std::string kDefault = SKINNING_SOURCE_DATA_DIR "/default";
// Methods that set up in no time (the faulty plugin's working variants), for runs
// that test writing rather than the methods.
const std::vector<std::string> kFast = {"--handles",  "faulty", "--handles-param", "fault=none",
                                        "--solver",   "faulty", "--solver-param",  "fault=none",
                                        "--deformer", "rigid",  "--size",          "640x400"};

// The frame delays (centiseconds) of a GIF file's bytes, read block by block
// (header, color tables, extensions, images) as the GIF89a specification lays
// them out; an empty list for what is not a GIF.
std::vector<int> gifFrameDelays(const std::string& bytes) {
  std::vector<int> delays;
  auto at = [&](std::size_t i) { return i < bytes.size() ? static_cast<unsigned char>(bytes[i]) : 0u; };
  if (bytes.compare(0, 3, "GIF") != 0 || bytes.size() < 13) return delays;
  std::size_t i = 13;
  if (at(10) & 0x80) i += 3u << ((at(10) & 7) + 1);  // global color table
  auto skipSubBlocks = [&] {
    while (i < bytes.size() && at(i) != 0) i += at(i) + 1;
    ++i;
  };
  while (i < bytes.size()) {
    const unsigned block = at(i++);
    if (block == 0x3b) break;  // trailer
    if (block == 0x21) {       // extension: label, sub-blocks
      const unsigned label = at(i++);
      if (label == 0xf9 && at(i) == 4) delays.push_back(static_cast<int>(at(i + 2) | (at(i + 3) << 8)));
      skipSubBlocks();
    } else if (block == 0x2c) {  // image: descriptor, local colors, LZW size, data
      const unsigned packed = at(i + 8);
      i += 9;
      if (packed & 0x80) i += 3u << ((packed & 7) + 1);
      ++i;
      skipSubBlocks();
    } else {
      return {};
    }
  }
  return delays;
}

std::vector<std::string> fast(std::vector<std::string> extra) {
  std::vector<std::string> args = {kDefault};
  args.insert(args.end(), kFast.begin(), kFast.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(ViewerCommandLine, HelpNeedsNoDisplay) {
  for (const char* help : {"--help", "-h"}) {
    const std::vector<std::string> args = {help};
    const RunResult r = runViewer(args, {.withoutDisplay = true});
    EXPECT_EQ(r.exitCode, 0) << describe(args, r);
    EXPECT_NE(r.output.find("usage: skinning-viewer"), std::string::npos) << describe(args, r);
  }
}

TEST(ViewerCommandLine, RejectsBadOptionsNamingTheOptionAndTheRange) {
  const std::string gif = (fs::temp_directory_path() / "skinning-viewer-never-written.gif").string();
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expected;  // fragments of the message
  };
  const std::vector<Case> cases = {
      {{"--size", "30000x30000"}, {"--size 30000x30000", "[64, 8192]"}},
      {{"--size", "64x99999999999999999999"}, {"--size", "[64, 8192]"}},
      {{"--size", "axb"}, {"--size 'axb'", "WIDTHxHEIGHT"}},
      {{"--size", "800"}, {"--size '800'", "WIDTHxHEIGHT"}},
      {{"--size", "800x"}, {"--size '800x'", "WIDTHxHEIGHT"}},
      {{"--size", "-800x600"}, {"--size '-800x600'"}},
      {{"--size", "800x600x2"}, {"--size '800x600x2'"}},
      {{"--size", "8e2x600"}, {"--size '8e2x600'"}},
      {{"--bone", "99"}, {"--bone", "99", "[0, "}},
      {{"--bone", "-1"}, {"--bone", "[0, "}},
      {{"--bone", "2.5"}, {"--bone"}},
      {{"--color", "bogus"}, {"--color 'bogus'", "shading|handles|handle|weights|bones"}},
      {{"--duration", "-1"}, {"--duration -1", "[0.1, 600]"}},
      {{"--duration", "0"}, {"--duration 0", "[0.1, 600]"}},
      {{"--duration", "inf"}, {"--duration"}},
      {{"--duration", "nan"}, {"--duration"}},
      {{"--time", "-0.5"}, {"--time -0.5", "[0, "}},
      {{"--duration", "2", "--time", "2.5"}, {"--time 2.5", "[0, 2]"}},
      {{"--time", "1e9"}, {"--time", "[0, "}},
      {{"--pitch", "120"}, {"--pitch 120", "[-89, 89]"}},
      {{"--frames", "1", "--record", gif}, {"--frames", "[2, "}},
      {{"--skeleton", "bold"}, {"--skeleton 'bold'", "thin, full, translucent or none"}},
      // The texture and checker modes need texture coordinates: refused naming the file (data/default has none).
      {{"--color", "checker"}, {"--color checker: ", "default has no texture coordinates"}},
      {{"--color", "texture"}, {"--color texture: ", "default has no texture coordinates"}},
      {{"--color", "texture", "--checker-scale", "8"}, {"--checker-scale is only used with --color checker"}},
      {{"--color", "checker", "--checker-scale", "0"}, {"--checker-scale", "[1, 1024]"}},
      {{"--view", "deformer=dqs,skeleton=bold"}, {"skeleton=bold", "full, thin, translucent or none"}},
      {{"--skeleton", "thin", "--no-skeleton"}, {"--skeleton thin", "--no-skeleton"}},
      {{"--bone-labels", "--no-bone-labels"}, {"--bone-labels", "--no-bone-labels"}},
      {{"--slice", "--slice-at", "1.5"}, {"--slice-at 1.5", "[0, 1]"}},
      {{"--slice-at", "0.5"}, {"--slice-at", "needs --slice"}},
      {{"--slice", "--slice-tilt", "100,0"}, {"--slice-tilt 100,0", "[-89, 89]"}},
      {{"--slice", "--slice-tilt", "20"}, {"--slice-tilt '20'", "A,B"}},
      {{"--no-such-option"}, {"unknown option --no-such-option"}},
      {{"--size"}, {"--size needs a value"}},
      {{kDefault, kDefault}, {"at most one"}},
      {{"/no/such/character"}, {"/no/such/character"}},
  };
  for (const Case& c : cases) {
    // Without a display: every option is checked before it is needed.
    const RunResult r = runViewer(c.args, {.withoutDisplay = true});
    EXPECT_EQ(r.exitCode, 1) << describe(c.args, r);
    EXPECT_NE(r.output.find("skinning-viewer: error: "), std::string::npos) << describe(c.args, r);
    for (const auto& fragment : c.expected)
      EXPECT_NE(r.output.find(fragment), std::string::npos) << "'" << fragment << "' missing: " << describe(c.args, r);
    EXPECT_EQ(r.output.find("stoi"), std::string::npos) << describe(c.args, r);
  }
  EXPECT_FALSE(fs::exists(gif));
}

TEST(ViewerCommandLine, ScreenshotIntoAMissingFolderFailsBeforeRendering) {
  const ScratchFolder dir("viewer");
  const std::string target = (dir / "missing/shot.png").string();
  const std::vector<std::string> args = {kDefault, "--screenshot", target};
  // No display: the path is refused before the window (and any rendering) exists.
  const RunResult r = runViewer(args, {.withoutDisplay = true});
  EXPECT_EQ(r.exitCode, 1) << describe(args, r);
  EXPECT_NE(r.output.find(target), std::string::npos) << describe(args, r);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << describe(args, r);
  EXPECT_TRUE(fileNames(dir).empty());
}

TEST(ViewerCommandLine, ScreenshotIntoAReadOnlyFolderFailsBeforeRendering) {
  const ScratchFolder dir("viewer");
  const fs::path readOnly = dir / "read-only";
  fs::create_directory(readOnly);
  fs::permissions(readOnly, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  // The unprivileged user must be able to run the viewer at all: a checkout in a
  // private folder (mktemp -d makes 0700) is out of its reach.
  const RunResult probe = runViewer({"--help"}, {.withoutDisplay = true, .unprivileged = true});
  if (probe.exitCode == 127 || probe.exitCode == 126)
    GTEST_SKIP() << "the unprivileged user cannot run " << SKINNING_VIEWER_BINARY
                 << " (its folder is not readable by others)";
  for (const char* option : {"--screenshot", "--record"}) {
    const std::string target = (readOnly / (std::string(option) == "--record" ? "a.gif" : "a.png")).string();
    const std::vector<std::string> args = {kDefault, option, target};
    const RunResult r = runViewer(args, {.withoutDisplay = true, .unprivileged = true});
    EXPECT_EQ(r.exitCode, 1) << describe(args, r);
    EXPECT_NE(r.output.find("cannot write in folder " + readOnly.string()), std::string::npos) << describe(args, r);
    EXPECT_TRUE(fs::is_empty(readOnly));
  }
}

TEST(ViewerCommandLine, WritesCompleteScreenshotsAndRecordings) {
  const ScratchFolder dir("viewer");
  const std::vector<std::string> shot = fast({"--time", "1", "--screenshot", (dir / "shot.png").string()});
  RunResult r = runViewer(shot);
  ASSERT_EQ(r.exitCode, 0) << describe(shot, r);
  const std::string png = readFile(dir / "shot.png");
  EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_NE(png.find("IEND"), std::string::npos);
  QImage image;
  EXPECT_TRUE(image.loadFromData(reinterpret_cast<const uchar*>(png.data()), static_cast<int>(png.size()), "PNG"));
  EXPECT_GT(coverage(image, 0, image.width()), 0.02);

  // 7 frames over 1.5 s: 150 cs do not divide by 7, the delays still add up to 1.5 s.
  const std::vector<std::string> record =
      fast({"--frames", "7", "--duration", "1.5", "--record", (dir / "anim.gif").string()});
  r = runViewer(record);
  ASSERT_EQ(r.exitCode, 0) << describe(record, r);
  const std::string gif = readFile(dir / "anim.gif");
  EXPECT_EQ(gif.substr(0, 6), "GIF89a");
  EXPECT_EQ(gif.back(), '\x3b') << "the GIF trailer ends the file";
  const std::vector<int> delays = gifFrameDelays(gif);
  ASSERT_EQ(delays.size(), 7u);
  int total = 0;
  for (int d : delays) {
    total += d;
    EXPECT_TRUE(d == 21 || d == 22) << d << " cs: 150 / 7 = 21.4";
  }
  EXPECT_EQ(total, 150) << "one loop plays exactly the duration";
  EXPECT_EQ(fileNames(dir).size(), 2u) << "no temporary files left";
}

// --size is the picture's size; an experiment file gives the same picture as
// the flags that describe the same state; bad experiment files name the key.
TEST(ViewerCommandLine, ExperimentFilesAndExactSizes) {
  const ScratchFolder dir("viewer");
  const std::vector<std::string> flags = {kDefault,
                                          "--deformer",
                                          "rigid",
                                          "--compare",
                                          "rigid",
                                          "--color",
                                          "difference",
                                          "--bone",
                                          "2",
                                          "--twist",
                                          "60",
                                          "--pose",
                                          "rest",
                                          "--size",
                                          "640x360",
                                          "--screenshot",
                                          (dir / "flags.png").string()};
  RunResult r = runViewer(flags);
  ASSERT_EQ(r.exitCode, 0) << describe(flags, r);
  std::ofstream(dir / "experiment.json") << R"({"version": 1, "character": ")" << kDefault << R"(",
    "views": [{"handles": {"name": "file"}, "deformer": {"name": "rigid"}}, {"deformer": {"name": "rigid"}}],
    "color": {"mode": "difference", "bone": 2},
    "pose": {"source": "rest", "bones": [{"bone": 2, "twist": 60}]}})";
  const std::vector<std::string> experiment = {"--experiment", (dir / "experiment.json").string(), "--size", "640x360",
                                               "--screenshot", (dir / "experiment.png").string()};
  r = runViewer(experiment);
  ASSERT_EQ(r.exitCode, 0) << describe(experiment, r);
  QImage a, b;
  ASSERT_TRUE(a.load(QString::fromStdString((dir / "flags.png").string())));
  ASSERT_TRUE(b.load(QString::fromStdString((dir / "experiment.png").string())));
  EXPECT_EQ(a.size(), QSize(640, 360));
  EXPECT_EQ(a, b);

  std::ofstream(dir / "bad.json") << R"({"views": [{"deformer": {"name": 7}}]})";
  r = runViewer({"--experiment", (dir / "bad.json").string(), "--screenshot", (dir / "bad.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("bad.json"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("views[0].deformer.name"), std::string::npos) << r.output;
  r = runViewer({"--experiment", (dir / "experiment.json").string(), "--deformer", "lbs", "--screenshot",
                 (dir / "x.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("cannot be combined with --experiment"), std::string::npos) << r.output;
  // A method the loaded plugins lack: the message names the experiment that asked for it.
  std::ofstream(dir / "unknown.json") << R"({"views": [{"deformer": {"name": "nosuch"}}]})";
  r = runViewer({"--experiment", (dir / "unknown.json").string(), "--screenshot", (dir / "bad.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("no deformer plugin named 'nosuch'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the methods (views) of the experiment " + (dir / "unknown.json").string()),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

// --record FILE.mp4 encodes with ffmpeg, all or nothing.
TEST(ViewerCommandLine, RecordsMp4WithFfmpeg) {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg is not installed";
  const ScratchFolder dir("viewer");
  const std::vector<std::string> record = fast({"--frames", "6", "--record", (dir / "anim.mp4").string()});
  const RunResult r = runViewer(record);
  ASSERT_EQ(r.exitCode, 0) << describe(record, r);
  const std::string mp4 = readFile(dir / "anim.mp4");
  ASSERT_GT(mp4.size(), 100u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp") << "an ISO media file";
  EXPECT_EQ(fileNames(dir).size(), 1u) << "no partial file left";
}

TEST(ViewerCommandLine, ScreenshotToAFullDeviceFails) {
  const std::vector<std::string> args = fast({"--screenshot", "/dev/full"});
  const RunResult r = runViewer(args);
  EXPECT_EQ(r.exitCode, 1) << describe(args, r);
  EXPECT_NE(r.output.find("skinning-viewer: error: /dev/full"), std::string::npos) << describe(args, r);
  EXPECT_EQ(r.output.find("wrote"), std::string::npos) << describe(args, r);
}

TEST(ViewerCommandLine, AFailedRecordLeavesThePreviousFileByteIdentical) {
  const ScratchFolder dir("viewer");
  const fs::path target = dir / "anim.gif";
  const std::string previous = "GIF89a: the previous recording, which must survive\n";
  std::ofstream(target, std::ios::binary) << previous;

  // The write fails: the file-size limit (ulimit -f) is far below the GIF's size.
  const std::vector<std::string> limited = fast({"--frames", "4", "--record", target.string()});
  RunResult r = runViewer(limited, {.fileSizeLimit = 4096});
  EXPECT_EQ(r.exitCode, 1) << describe(limited, r);
  EXPECT_NE(r.output.find("skinning-viewer: error: " + target.string()), std::string::npos) << describe(limited, r);
  EXPECT_EQ(readFile(target), previous);
  EXPECT_EQ(fileNames(dir), std::vector<std::string>{"anim.gif"}) << "no temporary files left";

  // The deformer fails on a frame: nothing is written.
  const std::vector<std::string> faulty = {kDefault,  "--deformer",   "faulty",       "--param", "fault=nan",
                                           "--param", "stage=deform", "--size",       "640x400", "--frames",
                                           "4",       "--record",     target.string()};
  r = runViewer(faulty);
  EXPECT_EQ(r.exitCode, 1) << describe(faulty, r);
  EXPECT_NE(r.output.find("deformer 'faulty'"), std::string::npos) << describe(faulty, r);
  EXPECT_EQ(readFile(target), previous);
  EXPECT_EQ(fileNames(dir), std::vector<std::string>{"anim.gif"});
}

TEST(ViewerCommandLine, PluginFaultsInHeadlessRunsExitWithTheMessage) {
  const ScratchFolder dir("viewer");
  const std::string shot = (dir / "x.png").string();
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {{kDefault, "--deformer", "faulty", "--param", "fault=nan", "--param", "stage=deform", "--screenshot", shot},
       {"deformer 'faulty'", "NaN"}},
      {fast({"--deformer", "faulty", "--param", "fault=wrong-size", "--param", "stage=deform", "--screenshot", shot}),
       {"deformer 'faulty'"}},
      {fast({"--deformer", "faulty", "--param", "fault=int", "--screenshot", shot}), {"setting up", "faulty"}},
      {{kDefault, "--handles", "faulty", "--handles-param", "fault=custom", "--screenshot", shot},
       {"setting up", "faulty"}},
  };
  for (const Case& c : cases) {
    const RunResult r = runViewer(c.args);
    EXPECT_EQ(r.exitCode, 1) << describe(c.args, r);
    EXPECT_NE(r.output.find("skinning-viewer: error: "), std::string::npos) << describe(c.args, r);
    for (const auto& fragment : c.expected)
      EXPECT_NE(r.output.find(fragment), std::string::npos) << "'" << fragment << "' missing: " << describe(c.args, r);
    EXPECT_FALSE(fs::exists(shot)) << describe(c.args, r);
  }
}

// ---------------------------------------------------------------------------
// References per view and the values export (issue 25)

// Every bad reference is refused before the display opens, naming the view and why.
TEST(ViewerCommandLine, RefusesBadReferencesBeforeTheDisplayOpens) {
  const ScratchFolder dir("viewer");
  const fs::path sequence = dir.path() / "sequence";
  fs::create_directories(sequence);
  { std::ofstream(sequence / "frame_0.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"; }
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {{"--view", "deformer=rigid,reference=view2"}, {"view 2", "cannot be its own reference"}},
      {{"--view", "deformer=rigid,reference=view4"}, {"view 4 does not exist"}},
      {{"--reference", "example9"}, {"example 9 does not exist", "4 example poses"}},
      {{"--reference", "sideways"}, {"--reference 'sideways'", "rest, viewK, exampleN"}},
      {{"--view", "reference=upside"}, {"--view 'reference=upside'", "reference 'upside'"}},
      {{"--reference", "sequence"}, {"no truth sequence", "--truth-sequence"}},
      {{"--reference", "skin"}, {"without its own skin weights"}},
      {{"--reference", "sequence", "--truth-sequence", sequence.string()}, {"frame_0.obj", "3 vertices"}},
      {{"--export-values", (dir.path() / "values.txt").string()}, {"--export-values", ".csv or .ply"}},
  };
  for (const Case& c : cases) {
    const RunResult r = runViewer(fast(c.args), {.withoutDisplay = true});
    EXPECT_EQ(r.exitCode, 1) << describe(c.args, r);
    for (const auto& fragment : c.expected)
      EXPECT_NE(r.output.find(fragment), std::string::npos) << "'" << fragment << "' missing: " << describe(c.args, r);
  }
}

// --export-values writes the values of every view at --time: a CSV with one column per
// view, or one PLY per view appearing together; a headless run like --screenshot.
TEST(ViewerCommandLine, ExportsThePerVertexValuesOfEveryView) {
  const ScratchFolder dir("viewer");
  const std::string csv = (dir.path() / "signed.csv").string();
  const std::vector<std::string> views = {
      "--color", "signed", "--reference", "rest", "--view",  "deformer=rigid,reference=view1",
      "--pose",  "rest",   "--bone",      "0",    "--twist", "90"};
  std::vector<std::string> args = views;
  args.insert(args.end(), {"--export-values", csv});
  RunResult r = runViewer(fast(args));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(csv);
  std::string line;
  std::vector<std::string> comments;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) comments.push_back(line);
  EXPECT_EQ(line.rfind("vertex,\"view 1: rigid", 0), 0u) << "names with commas are quoted: " << line;
  EXPECT_NE(line.find("vs rest (mesh units)"), std::string::npos) << line;
  EXPECT_NE(line.find("view 2: rigid"), std::string::npos) << line;
  EXPECT_NE(line.find("vs view 1 (mesh units)"), std::string::npos) << line;
  ASSERT_FALSE(comments.empty());
  EXPECT_EQ(comments.front(), "# color mode: signed");
  int rows = 0;
  bool moved = false;
  while (std::getline(in, line)) {
    const std::vector<std::string> row = skinning::test::csvFields(line);
    ASSERT_EQ(row.size(), 3u) << line;
    EXPECT_EQ(std::stoi(row[0]), rows++);
    moved = moved || std::stod(row[1]) != 0;
    EXPECT_EQ(std::stod(row[2]), 0.0) << "the same methods: view 2 equals view 1";
  }
  EXPECT_EQ(rows, 2082) << "one row per vertex of the default character";
  EXPECT_TRUE(moved) << "view 1 moved from rest: bone 0 twisted";

  args = views;
  args.insert(args.end(), {"--export-values", (dir.path() / "signed.ply").string()});
  r = runViewer(fast(args));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* name : {"signed_view1.ply", "signed_view2.ply"}) {
    std::ifstream ply(dir.path() / name);
    ASSERT_TRUE(ply) << name;
    std::string header, l;
    while (std::getline(ply, l) && l != "end_header") header += l + "\n";
    EXPECT_NE(header.find("element vertex 2082\n"), std::string::npos) << header;
    EXPECT_NE(header.find("property double signed_deviation\n"), std::string::npos) << header;
  }
  EXPECT_FALSE(fs::exists(dir.path() / "signed.ply")) << "one file per view, named _viewI";
}

// Posing by hand and keyed clips: --pose-bone, --key, --clip, --save-clip, --gizmo.

// kFast with lbs (a deformer whose rig glTF can hold) instead of rigid.
std::vector<std::string> fastLbs(std::vector<std::string> extra) {
  std::vector<std::string> args = fast(std::move(extra));
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--deformer") args[i + 1] = "lbs";
  return args;
}

std::vector<std::string> namesIn(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(ViewerCommandLine, PosingOptionsAreCheckedBeforeTheDisplayOpens) {
  const ScratchFolder dir("vposing");
  const std::string weights = dir.write("W.dmat", "1 1\n0.5\n").string();
  const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> cases = {
      {{"--pose-bone", "1:30,0"}, {"--pose-bone '1:30,0'", "K:TWIST,BEND,SIDE"}},
      {{"--pose-bone", "x:30,0,0"}, {"--pose-bone 'x:30,0,0'"}},
      {{"--pose-bone", "99:30,0,0"}, {"--pose-bone 99:30,0,0", "bone 99 does not exist"}},
      {{"--pose-bone", "1:400,0,0"}, {"--pose-bone 1:400,0,0", "[-360, 360]"}},
      {{"--pose-bone", "1:30,0,0", "--pose-bone", "1:0,10,0"}, {"bone 1 is posed twice"}},
      {{"--bone", "2", "--twist", "30", "--pose-bone", "2:0,10,0"}, {"bone 2 is posed twice"}},
      {{"--key", "0.5:1"}, {"--key '0.5:1'"}},
      {{"--key", "q:1:30,0,0"}, {"--key 'q:1:30,0,0'", "T:K:TWIST,BEND,SIDE"}},
      {{"--key", "99:1:30,0,0"}, {"--key 99:1:30,0,0", "outside the animation"}},
      {{"--key", "0:1:30,0,0", "--key", "0:1:0,5,0"}, {"bone 1 is keyed twice"}},
      {{"--save-clip", (dir / "c" / "pose.dmat").string()}, {"--save-clip", "there are no keys"}},
      {{"--key", "0:1:30,0,0", "--save-clip", dir.path().string()}, {"W.dmat", "not a clip's file"}},
      {{"--key", "0:1:30,0,0", "--save-clip", (dir / "walk.dmat").string()}, {"walk.dmat", "DIR/pose.dmat"}},
      {{"--key", "0:1:30,0,0", "--save-clip", (dir / "clip.xyz").string()}, {"clip.xyz"}},
      {{"--clip", (dir / "none" / "pose.dmat").string()}, {"pose.dmat"}},
      {{"--gizmo", "maybe"}, {"--gizmo 'maybe'", "auto, on or off"}},
      {{"--pose", "clips"}, {"--pose 'clips'", "clip"}},
  };
  for (const auto& [extra, expected] : cases) {
    const std::vector<std::string> args = fast(extra);
    const RunResult r = runViewer(args, {.withoutDisplay = true});
    EXPECT_EQ(r.exitCode, 1) << describe(args, r);
    for (const auto& fragment : expected)
      EXPECT_NE(r.output.find(fragment), std::string::npos) << "'" << fragment << "' missing: " << describe(args, r);
  }
  EXPECT_TRUE(fs::exists(weights));
  EXPECT_FALSE(fs::exists(dir / "pose.dmat"));
}

TEST(ViewerCommandLine, KeysSavedAsACourseClipAndAsGltfAndLoadedBack) {
  const ScratchFolder dir("vkeys");
  const std::string folder = (dir / "clip").string();
  const std::vector<std::string> save = fastLbs(
      {"--key", "0:1:30,0,0", "--key", "1:1:-20,40,0", "--key", "1:3:0,0,60", "--save-clip", folder + "/pose.dmat"});
  const RunResult r = runViewer(save);
  ASSERT_EQ(r.exitCode, 0) << describe(save, r);
  EXPECT_EQ(namesIn(folder), (std::vector<std::string>{"pose.dmat", "times.dmat"}));
  // times.dmat: the two key times; pose.dmat: K rows per key.
  EXPECT_EQ(readFile(dir / "clip" / "times.dmat").substr(0, 4), "1 2\n");
  // The clip plays back from the folder and is written again as glTF.
  const std::string glb = (dir / "clip.glb").string(), shot = (dir / "clip.png").string();
  const std::vector<std::string> convert = fastLbs(
      {"--clip", folder, "--pose", "clip", "--time", "0.5", "--gizmo", "on", "--screenshot", shot, "--save-clip", glb});
  const RunResult c = runViewer(convert);
  ASSERT_EQ(c.exitCode, 0) << describe(convert, c);
  EXPECT_TRUE(fs::file_size(glb) > 0);
  EXPECT_FALSE(QImage(QString::fromStdString(shot)).isNull());
  // And the glTF loads back as a clip.
  const std::vector<std::string> reload =
      fastLbs({"--clip", glb, "--pose", "clip", "--save-clip", (dir / "again").string()});
  const RunResult a = runViewer(reload);
  ASSERT_EQ(a.exitCode, 0) << describe(reload, a);
  EXPECT_EQ(readFile(dir / "again" / "times.dmat").substr(0, 4), "1 2\n");
}

// ---------------------------------------------------------------------------
// One experiment format for the viewer and `skinning evaluate --config`
// (skinning/experiment_file.h).

namespace {

// Three views that differ in each step, with parameters.
skinning::gui::ViewerSettings threeViews() {
  skinning::gui::ViewerSettings s;
  s.dataset = QString::fromStdString(kDefault);
  s.views = {{{"cylinder", {"fill-empty=false"}}, {"harmonic", {"max-influences=4"}}, {"lbs", {}}},
             {{"cylinder", {"fill-empty=false"}}, {"harmonic", {"max-influences=4"}}, {"dqs", {}}},
             {{"file", {}}, {"harmonic", {}}, {"lbs", {"max-influences=2"}}}};
  s.colorMode = "difference";
  s.bone = 1;
  return s;
}

}  // namespace

TEST(ViewerCommandLine, SavedViewerStateIsAnEvaluationPlan) {
  const skinning::gui::ViewerSettings s = threeViews();
  const skinning::evaluation::Plan plan =
      skinning::evaluation::parsePlan(skinning::gui::experimentJson(s), "saved.json", "/");
  EXPECT_EQ(plan.characters, std::vector<std::string>{kDefault});
  ASSERT_EQ(plan.methods.size(), 3u) << "each view is a method";
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(plan.methods[i].handles.name, s.views[i].handles.name);
    EXPECT_EQ(plan.methods[i].handles.parameters, s.views[i].handles.parameters);
    EXPECT_EQ(plan.methods[i].solver.name, s.views[i].solver.name);
    EXPECT_EQ(plan.methods[i].solver.parameters, s.views[i].solver.parameters);
    EXPECT_EQ(plan.methods[i].deformer.name, s.views[i].deformer.name);
    EXPECT_EQ(plan.methods[i].deformer.parameters, s.views[i].deformer.parameters);
  }
  EXPECT_EQ(plan.poseSets, skinning::evaluation::Plan{}.poseSets);
}

TEST(ViewerCommandLine, SavedEvaluationPlanOpensInTheViewer) {
  skinning::evaluation::Plan plan;
  plan.characters = {kDefault, "/data/other"};
  plan.methods = {{{"cylinder", {}}, {"bbw", {"order=2"}}, {"lbs", {}}}, {{}, {"harmonic", {}}, {"dqs", {}}}};
  plan.poseSets = {"stress"};
  const skinning::ExperimentFile file =
      skinning::parseExperimentFile(skinning::evaluation::planToJson(plan), "experiment.json", "/");
  const skinning::gui::ViewerSettings s = skinning::gui::settingsOf(file, "experiment.json");
  EXPECT_EQ(s.dataset.toStdString(), kDefault) << "the first character";
  ASSERT_EQ(s.views.size(), 2u);
  EXPECT_EQ(s.views[0].handles.name, "cylinder");
  EXPECT_EQ(s.views[0].solver.parameters, std::vector<std::string>{"order=2"});
  EXPECT_EQ(s.views[1].handles.name, "") << "the character's default handles";
  EXPECT_EQ(s.views[1].solver.name, "harmonic");
  EXPECT_EQ(s.views[1].deformer.name, "dqs");
  EXPECT_EQ(s.colorMode, skinning::gui::ViewerSettings{}.colorMode) << "the viewer's keys keep their defaults";
  // Picked methods (1-based) in the order given.
  const skinning::gui::ViewerSettings picked = skinning::gui::settingsOf(file, "experiment.json", {2, 1});
  ASSERT_EQ(picked.views.size(), 2u);
  EXPECT_EQ(picked.views[0].deformer.name, "dqs");
  EXPECT_EQ(picked.views[1].deformer.name, "lbs");
}

// A version-1 file of the docs' figures reads to the state its keys give.
TEST(ViewerCommandLine, VersionOneFigureExperimentReadsAsBefore) {
  const fs::path figure = fs::path(SKINNING_SOURCE_DATA_DIR) / ".." / "docs" / "figures" / "experiments" /
                          "bend_onehot_ddm_vs_deltamush.json";
  const skinning::gui::ViewerSettings s = skinning::gui::readExperiment(QString::fromStdString(figure.string()));
  EXPECT_EQ(s.dataset.toStdString(),
            (figure.parent_path() / "../../../../shared/data/cylinder").lexically_normal().string());
  ASSERT_EQ(s.views.size(), 3u);
  for (const auto& v : s.views) {
    EXPECT_EQ(v.handles.name, "cylinder") << "later views take the first one's";
    EXPECT_EQ(v.solver.name, "harmonic");
    EXPECT_EQ(v.deformer.parameters, std::vector<std::string>{"max-influences=1"});
  }
  EXPECT_EQ(s.views[0].deformer.name, "deltamush");
  EXPECT_EQ(s.views[1].deformer.name, "ddm");
  EXPECT_EQ(s.views[2].deformer.name, "lbs");
  EXPECT_EQ(s.colorMode, "difference");
  EXPECT_EQ(s.bone, 1);
  EXPECT_EQ(s.reference, "view 1");
  EXPECT_EQ(s.poseSource, "rest");
  ASSERT_EQ(s.boneRotations.size(), 2u);
  EXPECT_EQ(s.boneRotations[1].bend, 90);
  EXPECT_EQ(s.boneRotations[1].twist, 0);
  EXPECT_FALSE(s.camera.has_value()) << "no center: framed to the character";
  EXPECT_EQ(s.yaw, 90);
  EXPECT_EQ(s.pitch, 0);
  EXPECT_EQ(s.zoom, 1);
  // Saved again (version 2) and read back: the same state.
  const skinning::gui::ViewerSettings again = skinning::gui::settingsOf(
      skinning::parseExperimentFile(skinning::gui::experimentJson(s), "again.json", "/"), "again.json");
  EXPECT_EQ(skinning::gui::experimentJson(again), skinning::gui::experimentJson(s));
  EXPECT_NE(skinning::gui::experimentJson(s).find("\"version\": 2"), std::string::npos);
  // Every figure's file reads (a view per method) and, saved again, reads back to the same state.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(figure.parent_path())) {
    SCOPED_TRACE(entry.path().string());
    const skinning::gui::ViewerSettings read =
        skinning::gui::readExperiment(QString::fromStdString(entry.path().string()));
    EXPECT_EQ(read.views.size(), std::max<std::size_t>(1, skinning::readExperimentFile(entry.path()).methods.size()));
    const std::string saved = skinning::gui::experimentJson(read);
    EXPECT_EQ(skinning::gui::experimentJson(
                  skinning::gui::settingsOf(skinning::parseExperimentFile(saved, "saved.json", "/"), "saved.json")),
              saved);
    ++files;
  }
  EXPECT_GE(files, 10);
}

TEST(ViewerCommandLine, MoreThanFourMethodsNeedAPick) {
  const ScratchFolder dir("viewer");
  std::ofstream(dir / "grid.json") << R"({"version": 2, "character": ")" << kDefault << R"(",
    "deformers": ["rigid", "lbs", "dqs", "rigid", "lbs"]})";
  const std::string grid = (dir / "grid.json").string();
  RunResult r = runViewer({"--experiment", grid, "--screenshot", (dir / "all.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find(grid + ": 5 methods, the viewer shows at most 4"), std::string::npos) << r.output;
  r = runViewer({"--experiment", grid, "--methods", "1,6", "--screenshot", (dir / "all.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("--methods: method 6 is not in " + grid + " (it has 5 methods"), std::string::npos)
      << r.output;
  r = runViewer({"--experiment", grid, "--methods", "1,x", "--screenshot", (dir / "all.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("--methods '1,x'"), std::string::npos) << r.output;
  r = runViewer({"--experiment", grid, "--methods", "1,2,3,4,5", "--screenshot", (dir / "all.png").string()});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("--methods: 5 methods"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "all.png"));
  // Methods 1 and 4 (both rigid) give the picture of two rigid views given by flags.
  const std::vector<std::string> picked = {"--experiment", grid,      "--methods",    "1,4",
                                           "--size",       "320x200", "--screenshot", (dir / "picked.png").string()};
  r = runViewer(picked);
  ASSERT_EQ(r.exitCode, 0) << describe(picked, r);
  const std::vector<std::string> flags = {kDefault,    "--deformer",   "rigid",
                                          "--compare", "rigid",        "--size",
                                          "320x200",   "--screenshot", (dir / "flags.png").string()};
  r = runViewer(flags);
  ASSERT_EQ(r.exitCode, 0) << describe(flags, r);
  QImage a, b;
  ASSERT_TRUE(a.load(QString::fromStdString((dir / "picked.png").string())));
  ASSERT_TRUE(b.load(QString::fromStdString((dir / "flags.png").string())));
  EXPECT_EQ(a.size(), QSize(320, 200));
  EXPECT_EQ(a, b);
}

// What the viewer saves, `skinning evaluate --config` runs: its views are the grid's methods.
TEST(ViewerCommandLine, EvaluateRunsAFileTheViewerSaved) {
  const ScratchFolder dir("viewer");
  skinning::gui::ViewerSettings s;
  s.dataset = QString::fromStdString(kDefault);
  s.views = {{{}, {}, {"lbs", {}}}, {{}, {}, {"dqs", {}}}};
  std::ofstream(dir / "saved.json") << skinning::gui::experimentJson(s);
  RunOptions cli;
  cli.binary = SKINNING_CLI_BINARY;
  const std::vector<std::string> args = {"evaluate",
                                         "--config",
                                         (dir / "saved.json").string(),
                                         "--poses",
                                         "stress",
                                         "--stress-bones",
                                         "1",
                                         "--stress-steps",
                                         "3",
                                         "--no-plots",
                                         "--no-self-intersections",
                                         "--out-dir",
                                         (dir / "report").string()};
  const RunResult r = runViewer(args, cli);
  ASSERT_EQ(r.exitCode, 0) << describe(args, r);
  const std::string csv = readFile(dir / "report" / "results.csv");
  // 2 methods x (3 twist + 2 bend poses), plus the header.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 5) << csv;
  EXPECT_NE(csv.find(",\"lbs\",stress,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",\"dqs\",stress,"), std::string::npos) << csv;
  // What it saved beside the report opens in the viewer with the same methods.
  const skinning::gui::ViewerSettings back =
      skinning::gui::readExperiment(QString::fromStdString((dir / "report" / "experiment.json").string()));
  ASSERT_EQ(back.views.size(), 2u);
  EXPECT_EQ(back.views[0].deformer.name, "lbs");
  EXPECT_EQ(back.views[1].deformer.name, "dqs");
  EXPECT_EQ(fs::path(back.dataset.toStdString()), fs::absolute(kDefault).lexically_normal());
}

// ---------------------------------------------------------------------------
// The metrics over time, headless: --metrics-csv and --metrics-plot.

TEST(ViewerCommandLine, MetricsOverTimeAsCsvAndPlot) {
  const ScratchFolder dir("viewer");
  const std::vector<std::string> args = {kDefault,
                                         "--deformer",
                                         "lbs",
                                         "--compare",
                                         "dqs",
                                         "--pose",
                                         "stress",
                                         "--bone",
                                         "1",
                                         "--metrics",
                                         "volume,rms,twist",
                                         "--metrics-samples",
                                         "11",
                                         "--metrics-csv",
                                         (dir / "metrics.csv").string(),
                                         "--metrics-plot",
                                         (dir / "metrics.png").string(),
                                         "--size",
                                         "800x300"};
  const RunResult r = runViewer(args);
  ASSERT_EQ(r.exitCode, 0) << describe(args, r);
  std::istringstream csv(readFile(dir / "metrics.csv"));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "\"time [s]\",\"view 1 (file / harmonic / lbs): volume ratio to rest [ratio, 1 = rest]\","
            "\"view 1 (file / harmonic / lbs): twist collapse of the selected bone [ratio, 1 = none]\","
            "\"view 2 (file / harmonic / dqs): volume ratio to rest [ratio, 1 = rest]\","
            "\"view 2 (file / harmonic / dqs): RMS distance to view 1 [% of the rest diagonal]\","
            "\"view 2 (file / harmonic / dqs): twist collapse of the selected bone [ratio, 1 = none]\"");
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::stringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 11u);
  ASSERT_EQ(rows[0].size(), 6u);
  // t = 0 is the rest pose: volume 1, the views agree, nothing collapsed.
  EXPECT_EQ(rows[0][0], 0.0);
  EXPECT_NEAR(rows[0][1], 1.0, 1e-12);
  EXPECT_NEAR(rows[0][4], 0.0, 1e-12);
  EXPECT_NEAR(rows[0][2], 1.0, 1e-9);
  // Sample 5 of 11 is the middle: the 180 degree twist, where LBS pinches and DQS does not.
  EXPECT_NEAR(rows[5][0] / rows[10][0], 0.5, 1e-12);
  EXPECT_LT(rows[5][2], rows[5][5] - 0.1);
  QImage plot;
  ASSERT_TRUE(plot.load(QString::fromStdString((dir / "metrics.png").string())));
  EXPECT_EQ(plot.size(), QSize(800, 300));
  EXPECT_EQ(fileNames(dir).size(), 2u) << "no temporary files left";

  // Bad metric options are errors naming the option, before the display opens.
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--metrics", "volume,nope"}, "--metrics 'volume,nope'"},
      {{"--metrics-samples", "1"}, "--metrics-samples"},
      {{"--metrics-plot", (dir / "plot.jpg").string()}, "--metrics-plot"},
      {{"--metrics-csv", (dir / "same.png").string(), "--screenshot", (dir / "same.png").string()}, "same file"},
  };
  for (const auto& [extra, fragment] : bad) {
    std::vector<std::string> a = {kDefault};
    a.insert(a.end(), extra.begin(), extra.end());
    const RunResult e = runViewer(a, {.withoutDisplay = true});
    EXPECT_EQ(e.exitCode, 1) << describe(a, e);
    EXPECT_NE(e.output.find(fragment), std::string::npos) << describe(a, e);
  }
}
