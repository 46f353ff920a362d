// The `skinning` command-line tool run as a user runs it: the real binary, in a
// child process, on the project's default character (and on copies of the course
// datasets where a case needs one). Each test asserts the exit status, the
// message and the state of the output files afterwards. Faults of plugins come
// from the test-only plugin skinning_plugin_faulty.so (tests/support/faulty_plugin).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <sys/stat.h>

#include <Eigen/Core>

#include "run_process.h"
#include "scratch_folder.h"
#include "skinning/io/dmat.h"
#include "skinning/io/npy.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/session.h"
#include "test_data.h"

namespace fs = std::filesystem;
using skinning::test::ProcessOptions;
using skinning::test::ProcessResult;
using skinning::test::runProcess;
using skinning::test::ScratchFolder;

namespace {

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeFile(const fs::path& p, const std::string& content) { std::ofstream(p, std::ios::binary) << content; }

const fs::path kDefault = skinning::test::projectDataDir() / "default";

ProcessResult skinningCli(std::vector<std::string> args, ProcessOptions options = {}) {
  args.insert(args.begin(), SKINNING_CLI);
  // The tool's own plugins only, unless a test names more.
  if (!options.environment.count("SKINNING_PLUGIN_PATH")) options.environment["SKINNING_PLUGIN_PATH"] = std::nullopt;
  return runProcess(args, options);
}

ProcessOptions withFaultyPlugin() {
  ProcessOptions o;
  o.environment["SKINNING_PLUGIN_PATH"] = SKINNING_FAULTY_PLUGIN_DIR;
  return o;
}

// Files in `dir` (names), sorted; hidden ones included.
std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// A clean failure: exit status 1, no signal, one "skinning CMD: error: ..." line
// on stderr that contains `fragment`.
::testing::AssertionResult failsCleanly(const ProcessResult& r, const std::string& command,
                                        const std::string& fragment) {
  if (r.crashed() || r.exitCode != 1) return ::testing::AssertionFailure() << "expected exit 1: " << r.describe();
  const std::string prefix = "skinning " + command + ": error: ";
  if (r.err.find(prefix) == std::string::npos)
    return ::testing::AssertionFailure() << "no '" << prefix << "' line: " << r.describe();
  if (r.err.find(fragment) == std::string::npos)
    return ::testing::AssertionFailure() << "message lacks '" << fragment << "': " << r.describe();
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult succeeds(const ProcessResult& r) {
  if (r.crashed() || r.exitCode != 0) return ::testing::AssertionFailure() << r.describe();
  return ::testing::AssertionSuccess();
}

fs::path copyDataset(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
  return to;
}

}  // namespace

// ---- 1. Errors thrown inside plugins ------------------------------------------

TEST(CliPluginFaults, HarmonicErrorOnAHandleFileWithoutHandlesIsAMessage) {
  // Was: "skinning weights: error: " and SIGSEGV (the library was unloaded while
  // the exception was being reported).
  ScratchFolder s("cli");
  const fs::path dir = copyDataset(kDefault, s / "no_handles");
  const int n = 2082;
  std::string all = "1 " + std::to_string(n) + "\n";
  for (int i = 0; i < n; ++i) all += "-1\n";
  writeFile(dir / "handles.dmat", all);
  const ProcessResult r = skinningCli({"weights", dir.string(), "--out", (s / "W.dmat").string()});
  EXPECT_TRUE(failsCleanly(r, "weights", "no handle vertices"));
  EXPECT_FALSE(fs::exists(s / "W.dmat"));
}

TEST(CliPluginFaults, ContextWithADuplicatedExampleIsAMessage) {
  ScratchFolder s("cli");
  const fs::path dir = copyDataset(kDefault, s / "dup");
  fs::copy_file(dir / "eg0.obj", dir / "eg4.obj");
  fs::copy_file(dir / "eg0.dmat", dir / "eg4.dmat");
  const ProcessResult r =
      skinningCli({"deform", dir.string(), "--deformer", "context", "--time", "0", "--out", (s / "o.obj").string()});
  EXPECT_TRUE(failsCleanly(r, "deform", "context"));
  EXPECT_FALSE(fs::exists(s / "o.obj"));
}

// Every kind of throw from every entry point: a message naming the plugin, exit 1.
TEST(CliPluginFaults, EveryThrowFromEveryEntryPointIsACleanMessage) {
  ScratchFolder s("cli");
  const std::string out = (s / "out.obj").string();
  for (const std::string fault : {"error", "std", "custom", "int", "bad_alloc"}) {
    SCOPED_TRACE(fault);
    const std::string param = "fault=" + fault;
    const std::string expected = fault == "error"       ? "faulty plugin: fault 'error' in"
                                 : fault == "bad_alloc" ? "out of memory while"
                                 : fault == "int"       ? "not a std::exception"
                                                        : "faulty plugin: fault '" + fault + "'";
    EXPECT_TRUE(failsCleanly(
        skinningCli({"handles", kDefault.string(), "--handles", "faulty", "--param", param}, withFaultyPlugin()),
        "handles", expected));
    EXPECT_TRUE(failsCleanly(skinningCli({"weights", kDefault.string(), "--solver", "faulty", "--param", param, "--out",
                                          (s / "W.dmat").string()},
                                         withFaultyPlugin()),
                             "weights", expected));
    EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--deformer", "faulty", "--param", param,
                                          "--time", "0", "--out", out},
                                         withFaultyPlugin()),
                             "deform", expected));
    EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--deformer", "faulty", "--param", param,
                                          "--param", "stage=deform", "--time", "0", "--out", out},
                                         withFaultyPlugin()),
                             "deform", expected));
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(s / "W.dmat"));
  }
  // Non-framework exceptions name the plugin and the step.
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--deformer", "faulty", "--param", "fault=std",
                                        "--time", "0", "--out", out},
                                       withFaultyPlugin()),
                           "deform", "deformer 'faulty' failed while binding"));
  EXPECT_TRUE(failsCleanly(skinningCli({"weights", kDefault.string(), "--solver", "faulty", "--param",
                                        "fault=bad_alloc", "--out", (s / "W.dmat").string()},
                                       withFaultyPlugin()),
                           "weights", "weight solver 'faulty': out of memory while solving weights (2082 vertices"));
}

TEST(CliPluginFaults, TheDemoReportsAFailingMethodRunsTheOthersAndExitsOne) {
  ScratchFolder s("cli");
  const ProcessResult r =
      skinningCli({"demo", "--out-dir", (s / "demo").string(), "--frames", "2"}, withFaultyPlugin());
  EXPECT_TRUE(failsCleanly(r, "demo", "2 method(s) failed: handle selector 'faulty', deformer 'faulty'"));
  EXPECT_NE(r.out.find("FAILED: faulty plugin: fault 'error' in select"), std::string::npos) << r.out;
  for (const std::string d : {"lbs", "dqs", "perface", "context", "rigid"}) {
    EXPECT_TRUE(fs::exists(s / "demo" / d / "frame_0001.obj")) << d;
  }
  EXPECT_FALSE(fs::exists(s / "demo" / "faulty"));
}

// ---- 4. The output of deform() is checked ------------------------------------

TEST(CliPluginFaults, NanOrWrongSizedDeformerOutputIsAnErrorAndNothingIsWritten) {
  ScratchFolder s("cli");
  const std::string out = (s / "out.obj").string();
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--deformer", "faulty", "--param", "fault=nan",
                                        "--param", "stage=deform", "--time", "0.5", "--out", out},
                                       withFaultyPlugin()),
                           "deform",
                           "deformer 'faulty' returned NaN or infinite coordinates for 1 of 2082 vertices (first: "
                           "vertex 2081)"));
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--deformer", "faulty", "--param",
                                        "fault=wrong-size", "--param", "stage=deform", "--time", "0.5", "--out", out},
                                       withFaultyPlugin()),
                           "deform", "deformer 'faulty' returned a 1041 x 3 matrix, expected 2082 x 3"));
  EXPECT_FALSE(fs::exists(out));
  // Wrong-sized handles and weights, and NaN weights, are refused as well.
  EXPECT_TRUE(
      failsCleanly(skinningCli({"handles", kDefault.string(), "--handles", "faulty", "--param", "fault=wrong-size"},
                               withFaultyPlugin()),
                   "handles", "handles: expected 2082 entries, got 2083"));
  EXPECT_TRUE(failsCleanly(skinningCli({"weights", kDefault.string(), "--solver", "faulty", "--param", "fault=nan",
                                        "--out", (s / "W.dmat").string()},
                                       withFaultyPlugin()),
                           "weights", "NaN"));
}

// ---- 2. Truncated and duplicate plugin libraries -------------------------------

TEST(CliPluginFiles, TruncatedLibrariesAreRefusedAndShadowNothing) {
  ScratchFolder s("cli");
  const std::string lbs = readFile(fs::path(SKINNING_PLUGIN_OUTPUT_DIR) / "skinning_plugin_lbs.so");
  ASSERT_GT(lbs.size(), 40000u);
  writeFile(s / "skinning_plugin_lbs_trunc.so", lbs.substr(0, 20000));
  writeFile(s / "skinning_plugin_lbs.so", lbs.substr(0, lbs.size() * 9 / 10));  // same name as the real one
  ProcessOptions o;
  o.environment["SKINNING_PLUGIN_PATH"] = s.path().string();
  const ProcessResult plugins = skinningCli({"plugins"}, o);
  ASSERT_TRUE(succeeds(plugins));
  EXPECT_NE(plugins.out.find((s / "skinning_plugin_lbs_trunc.so").string() + ": truncated: segment"), std::string::npos)
      << plugins.out;
  EXPECT_NE(plugins.out.find((s / "skinning_plugin_lbs.so").string() + ": truncated: the section headers"),
            std::string::npos)
      << plugins.out;
  // The real lbs is loaded and used.
  EXPECT_TRUE(std::regex_search(plugins.out, std::regex("deformer +lbs +" + std::string(SKINNING_PLUGIN_OUTPUT_DIR))))
      << plugins.out;
  EXPECT_TRUE(succeeds(skinningCli({"info", kDefault.string()}, o)));
  EXPECT_TRUE(succeeds(skinningCli(
      {"deform", kDefault.string(), "--deformer", "lbs", "--time", "0", "--out", (s / "o.obj").string()}, o)));
}

TEST(CliPluginFiles, TwoLibrariesWithTheSameMethodNameAreReportedWithTheWinner) {
  ScratchFolder s("cli");
  fs::copy_file(fs::path(SKINNING_PLUGIN_OUTPUT_DIR) / "skinning_plugin_lbs.so", s / "skinning_plugin_lbs_copy.so");
  ProcessOptions o;
  o.environment["SKINNING_PLUGIN_PATH"] = s.path().string();
  const ProcessResult r = skinningCli({"plugins"}, o);
  ASSERT_TRUE(succeeds(r));
  // The copy comes first on the search path, so it is the one used.
  EXPECT_NE(r.out.find("deformer 'lbs' is already provided by " + (s / "skinning_plugin_lbs_copy.so").string() +
                       " (loaded first, earlier on the search path), which is the one used"),
            std::string::npos)
      << r.out;
}

// ---- 6, 7, 8, 9. Outputs --------------------------------------------------------

TEST(CliOutputs, AFullDeviceIsAFailedWrite) {
  const ProcessResult r = skinningCli({"skeleton", kDefault.string(), "--out", "/dev/full"});
  EXPECT_TRUE(failsCleanly(r, "skeleton", "/dev/full: write failed: No space left on device"));
  EXPECT_TRUE(succeeds(skinningCli({"skeleton", kDefault.string(), "--out", "/dev/null"})));
}

TEST(CliOutputs, AFailedWriteLeavesThePreviousFileUntouchedAndNoTemporary) {
  ScratchFolder s("cli");
  const fs::path out = s / "frame.obj";
  ASSERT_TRUE(succeeds(skinningCli({"deform", kDefault.string(), "--time", "1", "--out", out.string()})));
  const std::string good = readFile(out);
  ASSERT_GT(good.size(), 50000u);
  ProcessOptions limited;
  limited.fileSizeLimitBytes = 20000;  // ulimit -f: the new file cannot be written whole
  for (const std::string cmd : {"deform", "weights"}) {
    SCOPED_TRACE(cmd);
    const ProcessResult r =
        cmd == "deform" ? skinningCli({"deform", kDefault.string(), "--time", "0", "--out", out.string()}, limited)
                        : skinningCli({"weights", kDefault.string(), "--out", out.string()}, limited);
    EXPECT_TRUE(failsCleanly(r, cmd, out.string() + ": write failed: File too large"));
    EXPECT_EQ(readFile(out), good);
    EXPECT_EQ(listing(s.path()), std::vector<std::string>{"frame.obj"});
  }
}

TEST(CliOutputs, AFrameFolderHoldsExactlyOneRun) {
  ScratchFolder s("cli");
  const fs::path dir = s / "frames";
  fs::create_directories(dir);
  writeFile(dir / "notes.txt", "mine");
  ASSERT_TRUE(succeeds(skinningCli({"deform", kDefault.string(), "--frames", "5", "--out-dir", dir.string()})));
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"frame_0000.obj", "frame_0001.obj", "frame_0002.obj",
                                                    "frame_0003.obj", "frame_0004.obj", "notes.txt"}));
  const ProcessResult second = skinningCli({"deform", kDefault.string(), "--frames", "2", "--out-dir", dir.string()});
  ASSERT_TRUE(succeeds(second));
  EXPECT_NE(second.out.find("removed 3 frame_*.obj files of an earlier run"), std::string::npos) << second.out;
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"frame_0000.obj", "frame_0001.obj", "notes.txt"}));
  // A run that fails half-way changes nothing.
  const std::string before = readFile(dir / "frame_0001.obj");
  ProcessOptions limited;
  limited.fileSizeLimitBytes = 20000;
  EXPECT_TRUE(
      failsCleanly(skinningCli({"deform", kDefault.string(), "--frames", "4", "--out-dir", dir.string()}, limited),
                   "deform", "File too large"));
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--deformer", "faulty", "--param", "fault=nan",
                                        "--param", "stage=deform", "--frames", "4", "--out-dir", dir.string()},
                                       withFaultyPlugin()),
                           "deform", "NaN"));
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"frame_0000.obj", "frame_0001.obj", "notes.txt"}));
  EXPECT_EQ(readFile(dir / "frame_0001.obj"), before);
  // Skeleton frames follow the same rule.
  ASSERT_TRUE(succeeds(skinningCli({"skeleton", kDefault.string(), "--frames", "3", "--out-dir", dir.string()})));
  ASSERT_TRUE(succeeds(skinningCli({"skeleton", kDefault.string(), "--frames", "1", "--out-dir", dir.string()})));
  EXPECT_EQ(listing(dir),
            (std::vector<std::string>{"frame_0000.obj", "frame_0001.obj", "notes.txt", "skeleton_0000.obj"}));
}

// `deform --out FRAMES.npy --dtype float32`: each frame is what the float
// deform of the same session gives (Session::deform into a float buffer), read
// back exactly: the float kernel for precision=float32, the double result
// rounded for the default. The weights are solved here and handed over as a
// binary .dmat, so both sides blend the same ones. A deformer that returns NaN
// writes nothing.
TEST(CliOutputs, Float32FramesAreTheFloatDeformOfTheSameFrames) {
  ScratchFolder s("cli");
  skinning::PluginManager plugins;
  plugins.loadDefaultPaths();
  skinning::Session session(plugins.registry(), skinning::Character::load(kDefault));
  session.selectHandles({"file", {}});
  session.solveWeights({"harmonic", {}});
  const fs::path weights = s / "W.dmat";
  skinning::io::writeDmatBinary(weights, session.weights());
  const skinning::Character& c = session.character();
  const Eigen::Index n = c.mesh.vertexCount();
  const std::vector<double> times = {0.0, 1.0, 2.0};  // --frames 3 over --duration 2
  for (const std::string deformer : {"lbs", "dqs"}) {
    for (const std::string precision : {"float32", "float64"}) {
      SCOPED_TRACE(deformer + " precision=" + precision);
      const fs::path out = s / (deformer + "_" + precision + ".npy");
      ASSERT_TRUE(succeeds(skinningCli({"deform", kDefault.string(), "--weights", weights.string(), "--deformer",
                                        deformer, "--param", "precision=" + precision, "--duration", "2", "--frames",
                                        "3", "--out", out.string(), "--dtype", "float32"})));
      const skinning::io::NpyArray file = skinning::io::readNpy(out);
      ASSERT_EQ(file.shape, (std::vector<std::int64_t>{3, n, 3}));
      EXPECT_EQ(fs::file_size(out), 128 + 3 * n * 3 * 4) << "a 128-byte header, then 4-byte floats";
      session.bindDeformer({deformer, {"precision=" + precision}});
      double largest = 0;
      for (std::size_t f = 0; f < times.size(); ++f) {
        skinning::PositionsF V(n, 3);
        session.deform(c.animation->sample(times[f], 2.0), V);
        for (Eigen::Index i = 0; i < n; ++i)
          for (int k = 0; k < 3; ++k)
            largest = std::max(largest, std::abs(file.values[(f * n + i) * 3 + k] - double(V(i, k))));
      }
      EXPECT_EQ(largest, 0.0) << "the file holds exactly the float deform's frames";
    }
  }
  const fs::path bad = s / "nan.npy";
  EXPECT_TRUE(
      failsCleanly(skinningCli({"deform", kDefault.string(), "--deformer", "faulty", "--param", "fault=nan", "--param",
                                "stage=deform", "--frames", "2", "--out", bad.string(), "--dtype", "float32"},
                               withFaultyPlugin()),
                   "deform", "returned NaN or infinite coordinates"));
  EXPECT_FALSE(fs::exists(bad));
}

// A folder another run is writing to (its lock held here, as a running
// `skinning` holds it: flock on the folder) is refused; nothing is changed or
// left behind, and once the lock is gone the run goes ahead.
TEST(CliOutputs, ARunIntoAFolderAnotherRunIsWritingIsRefused) {
  ScratchFolder s("cli");
  const fs::path dir = s / "frames";
  ASSERT_TRUE(succeeds(skinningCli({"deform", kDefault.string(), "--frames", "2", "--out-dir", dir.string()})));
  const auto before = listing(dir);
  const std::string first = readFile(dir / "frame_0001.obj");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--frames", "3", "--out-dir", dir.string()}),
                           "deform", dir.string() + ": another run is writing to this folder"));
  ::close(fd);
  EXPECT_EQ(listing(dir), before);
  EXPECT_EQ(readFile(dir / "frame_0001.obj"), first);
  EXPECT_EQ(listing(s.path()), (std::vector<std::string>{"frames"})) << "no stage left beside the folder";
  ASSERT_TRUE(succeeds(skinningCli({"deform", kDefault.string(), "--frames", "3", "--out-dir", dir.string()})));
  EXPECT_EQ(listing(dir).size(), 3u);
}

TEST(CliOutputs, OutputPathsAreCheckedBeforeAnyWork) {
  ScratchFolder s("cli");
  writeFile(s / "a_file", "x");
  for (const std::string& bad : {(s / "missing" / "W.dmat").string(), (s / "a_file" / "W.dmat").string()}) {
    SCOPED_TRACE(bad);
    const ProcessResult weights = skinningCli({"weights", kDefault.string(), "--out", bad});
    EXPECT_TRUE(failsCleanly(weights, "weights", bad));
    EXPECT_EQ(weights.out.find("weights: harmonic"), std::string::npos) << "solved before checking: " << weights.out;
    const ProcessResult deform = skinningCli({"deform", kDefault.string(), "--time", "0", "--out", bad});
    EXPECT_TRUE(failsCleanly(deform, "deform", bad));
    EXPECT_EQ(deform.out.find("deformer:"), std::string::npos) << deform.out;
  }
  EXPECT_TRUE(failsCleanly(skinningCli({"weights", kDefault.string(), "--out", s.path().string()}), "weights",
                           "is a directory"));
  EXPECT_TRUE(failsCleanly(
      skinningCli({"deform", kDefault.string(), "--frames", "2", "--out-dir", (s / "a_file" / "frames").string()}),
      "deform", "is not a folder"));
  EXPECT_TRUE(
      failsCleanly(skinningCli({"deform", kDefault.string(), "--frames", "2", "--out-dir", (s / "a_file").string()}),
                   "deform", "exists and is not a folder"));
}

// ---- 10. Command line -------------------------------------------------------------

TEST(CliArguments, TimesOutsideTheAnimationAreRefused) {
  ScratchFolder s("cli");
  const std::string out = (s / "o.obj").string();
  for (const std::string t : {"-5", "100"}) {
    EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--duration", "2", "--time", t, "--out", out}),
                             "deform", "--time " + t + " is outside the animation, which lasts [0, 2] s"));
    EXPECT_TRUE(failsCleanly(skinningCli({"skeleton", kDefault.string(), "--duration", "2", "--time", t, "--out", out}),
                             "skeleton", "is outside the animation"));
  }
  EXPECT_FALSE(fs::exists(out));
  const ProcessResult plus =
      skinningCli({"deform", kDefault.string(), "--duration", "2", "--time", "+1", "--out", out});
  EXPECT_TRUE(succeeds(plus));
  EXPECT_NE(plus.out.find("at t = 1 s of 2 s"), std::string::npos) << plus.out;
  EXPECT_TRUE(succeeds(skinningCli({"deform", kDefault.string(), "--duration", "2", "--time", "2", "--out", out})));
}

TEST(CliArguments, NonFiniteAndOutOfRangeNumbersAreRefused) {
  ScratchFolder s("cli");
  const std::string out = (s / "o.obj").string();
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--duration", "inf", "--time", "0", "--out", out}),
                           "deform", "--duration: NaN or infinite value: 'inf'"));
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--rate", "inf", "--time", "0", "--out", out}),
                           "deform", "--rate: NaN or infinite value: 'inf'"));
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--rate", "0", "--time", "0", "--out", out}),
                           "deform", "--rate must be positive"));
  EXPECT_TRUE(failsCleanly(skinningCli({"deform", kDefault.string(), "--duration", "0", "--time", "0", "--out", out}),
                           "deform", "--duration must be positive"));
  EXPECT_TRUE(failsCleanly(
      skinningCli({"deform", kDefault.string(), "--frames", "1000000000", "--out-dir", (s / "f").string()}), "deform",
      "--frames: 1000000000 is outside [1, 100000]"));
  EXPECT_TRUE(failsCleanly(
      skinningCli({"deform", kDefault.string(), "--frames", "99999999999999999999", "--out-dir", (s / "f").string()}),
      "deform", "--frames: integer too large: '99999999999999999999'"));
  EXPECT_FALSE(fs::exists(s / "f"));
}

TEST(CliArguments, OptionsThatWouldBeIgnoredAreRefused) {
  ScratchFolder s("cli");
  EXPECT_TRUE(failsCleanly(
      skinningCli({"deform", kDefault.string(), "--out", (s / "o.obj").string(), "--out-dir", (s / "f").string()}),
      "deform", "give --out FILE or --out-dir DIR, not both"));
  EXPECT_TRUE(failsCleanly(
      skinningCli({"deform", kDefault.string(), "--time", "1", "--frames", "3", "--out-dir", (s / "f").string()}),
      "deform", "--time applies to --out"));
  EXPECT_TRUE(failsCleanly(skinningCli({"describe", "nosuch"}), "describe", "no plugin named 'nosuch' (loaded:"));
  EXPECT_TRUE(succeeds(skinningCli({"describe", "lbs"})));
}

// ---- 11, 12. Unusual but legal input; directories in place of files ------------------

TEST(CliInput, ByteOrderMarkAndCarriageReturnsAreRead) {
  ScratchFolder s("cli");
  const fs::path dir = copyDataset(kDefault, s / "windows");
  std::string obj = readFile(dir / "rest.obj");
  std::string cr;
  for (char c : obj) cr += c == '\n' ? '\r' : c;
  writeFile(dir / "rest.obj", "\xEF\xBB\xBF" + cr);
  const ProcessResult r = skinningCli({"info", dir.string()});
  ASSERT_TRUE(succeeds(r));
  EXPECT_NE(r.out.find("vertices:             2082\nfaces:                4160"), std::string::npos) << r.out;
}

TEST(CliInput, ADirectoryInPlaceOfAFileIsNamedAsSuch) {
  ScratchFolder s("cli");
  const fs::path dir = copyDataset(kDefault, s / "dirs");
  fs::remove(dir / "rest.skel");
  fs::create_directory(dir / "rest.skel");
  EXPECT_TRUE(failsCleanly(skinningCli({"info", dir.string()}), "info", "rest.skel: is a directory"));
}

// ---- 3. Long solves report progress ------------------------------------------------

TEST(CliProgress, LongSolvesAndBindsPrintALineEveryInterval) {
  ScratchFolder s("cli");
  ProcessOptions o = withFaultyPlugin();
  o.environment["SKINNING_PROGRESS_INTERVAL"] = "0.25";
  const ProcessResult r =
      skinningCli({"deform", kDefault.string(), "--solver", "faulty", "--solver-param", "fault=slow", "--deformer",
                   "faulty", "--param", "fault=slow", "--time", "0", "--out", (s / "o.obj").string()},
                  o);
  ASSERT_TRUE(succeeds(r));
  std::size_t weightLines = 0, bindLines = 0;
  for (std::size_t at = 0; (at = r.err.find("weights: faulty: still working after ", at)) != std::string::npos; ++at)
    ++weightLines;
  for (std::size_t at = 0; (at = r.err.find("bind: faulty: still working after ", at)) != std::string::npos; ++at)
    ++bindLines;
  // 1.2 s each at one line per 0.25 s: about 4 lines, at least 2 even on a busy machine.
  EXPECT_GE(weightLines, 2u) << r.err;
  EXPECT_GE(bindLines, 2u) << r.err;
  EXPECT_NE(r.err.find("(slow test stage, "), std::string::npos) << r.err;
  // Quick steps print nothing, and 0 turns the lines off.
  o.environment["SKINNING_PROGRESS_INTERVAL"] = "0";
  const ProcessResult quiet = skinningCli(
      {"weights", kDefault.string(), "--solver", "faulty", "--param", "fault=slow", "--out", (s / "W.dmat").string()},
      o);
  ASSERT_TRUE(succeeds(quiet));
  EXPECT_EQ(quiet.err.find("still working"), std::string::npos) << quiet.err;
}

// ---- Characters in files: glTF in and out (issue 8) -----------------------------------

namespace {

bool gltfPluginLoaded() { return skinningCli({"plugins"}).out.find("reader          gltf") != std::string::npos; }

#define SKIP_WITHOUT_GLTF() \
  if (!gltfPluginLoaded()) GTEST_SKIP() << "the gltf plugin is not built (libtinygltf-dev missing)"

const fs::path kRiggedSimple = skinning::test::sharedDataDir() / "gltf" / "RiggedSimple" / "RiggedSimple.gltf";

Eigen::MatrixXd objVertices(const fs::path& file) {
  std::ifstream in(file);
  std::vector<Eigen::Vector3d> rows;
  std::string tag;
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    Eigen::Vector3d v;
    if (s >> tag && tag == "v" && s >> v.x() >> v.y() >> v.z()) rows.push_back(v);
  }
  Eigen::MatrixXd V(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i) V.row(static_cast<Eigen::Index>(i)) = rows[i].transpose();
  return V;
}

double largestDistance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  if (A.rows() != B.rows() || A.rows() == 0) return std::numeric_limits<double>::infinity();
  return (A - B).rowwise().norm().maxCoeff();
}

double diagonalOf(const Eigen::MatrixXd& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }

}  // namespace

TEST(CliFormats, InfoAndDeformOpenAGltfFileLikeAFolder) {
  SKIP_WITHOUT_GLTF();
  if (!fs::exists(kRiggedSimple)) GTEST_SKIP() << kRiggedSimple << " not found";
  const ProcessResult info = skinningCli({"info", kRiggedSimple.string()});
  ASSERT_TRUE(succeeds(info));
  for (const std::string line : {"vertices:             96", "faces:                188", "bones:                2",
                                 "animation clips:      2", "weights:              present"})
    EXPECT_NE(info.out.find(line), std::string::npos) << line << "\n" << info.out;
  ScratchFolder s("cli");
  const ProcessResult deform = skinningCli({"deform", kRiggedSimple.string(), "--solver", "file", "--deformer", "lbs",
                                            "--time", "0.5", "--out", (s / "f.obj").string()});
  ASSERT_TRUE(succeeds(deform));
  EXPECT_EQ(objVertices(s / "f.obj").rows(), 96);
  EXPECT_TRUE(failsCleanly(skinningCli({"info", kRiggedSimple.string(), "--animation", "7"}), "info",
                           "animation 7 does not exist (the file has 2 clips"));
}

// Handle selectors work on an imported skeleton even when the mesh is coarse:
// RiggedSimple has three vertex rings and no vertex inside either bone's
// cylinder, so both bones take their nearest free ring (fillEmptyBones).
// Harmonic weights on those handles reproduce the file's own rig to < 1% of
// the diagonal (measured 0.40% max, 0.15% RMS at t = 1 s).
TEST(CliFormats, OwnHandlesAndHarmonicWeightsOnAnImportedCoarseCharacter) {
  SKIP_WITHOUT_GLTF();
  if (!fs::exists(kRiggedSimple)) GTEST_SKIP() << kRiggedSimple << " not found";
  ScratchFolder s("cli");
  const ProcessResult frames =
      skinningCli({"deform", kRiggedSimple.string(), "--animation", "1", "--solver", "harmonic", "--handles",
                   "cylinder", "--deformer", "dqs", "--frames", "30", "--out-dir", (s / "frames").string()});
  ASSERT_TRUE(succeeds(frames));
  EXPECT_NE(frames.err.find("took the nearest free vertices instead: 0, 1"), std::string::npos) << frames.err;
  EXPECT_EQ(std::distance(fs::directory_iterator(s / "frames"), fs::directory_iterator{}), 30);
  ASSERT_TRUE(succeeds(skinningCli({"deform", kRiggedSimple.string(), "--solver", "file", "--deformer", "lbs", "--time",
                                    "1", "--out", (s / "file.obj").string()})));
  const Eigen::MatrixXd file = objVertices(s / "file.obj");
  for (const std::string handles : {"cylinder", "geometric"}) {
    SCOPED_TRACE(handles);
    ASSERT_TRUE(succeeds(skinningCli({"deform", kRiggedSimple.string(), "--solver", "harmonic", "--handles", handles,
                                      "--deformer", "lbs", "--time", "1", "--out", (s / "own.obj").string()})));
    EXPECT_LT(largestDistance(objVertices(s / "own.obj"), file), 0.01 * diagonalOf(file));
  }
}

TEST(CliFormats, ACourseFolderExportedToGltfAndReadBackDeformsIdentically) {
  SKIP_WITHOUT_GLTF();
  ScratchFolder s("cli");
  const fs::path glb = s / "default.glb";
  ASSERT_TRUE(succeeds(skinningCli({"export", kDefault.string(), "--deformer", "lbs", "--out", glb.string()})));
  for (const std::string t : {"0.3", "1", "1.77"}) {
    SCOPED_TRACE(t);
    ASSERT_TRUE(succeeds(skinningCli(
        {"deform", kDefault.string(), "--deformer", "lbs", "--time", t, "--out", (s / "folder.obj").string()})));
    ASSERT_TRUE(succeeds(skinningCli({"deform", glb.string(), "--solver", "file", "--deformer", "lbs", "--time", t,
                                      "--out", (s / "file.obj").string()})));
    const Eigen::MatrixXd folder = objVertices(s / "folder.obj");
    EXPECT_LT(largestDistance(objVertices(s / "file.obj"), folder), 1e-6 * diagonalOf(folder));
  }
  // Other deformers are baked as morph targets.
  const ProcessResult baked =
      skinningCli({"export", kDefault.string(), "--deformer", "dqs", "--out", (s / "dqs.gltf").string()});
  ASSERT_TRUE(succeeds(baked));
  EXPECT_NE(baked.out.find("as morph targets baked from 'dqs'"), std::string::npos) << baked.out;
  EXPECT_TRUE(failsCleanly(
      skinningCli({"export", kDefault.string(), "--deformer", "dqs", "--as", "skinned", "--out", glb.string()}),
      "export", "use --as morph"));
  EXPECT_TRUE(failsCleanly(skinningCli({"export", kDefault.string(), "--out", (s / "x.xyz").string()}), "export",
                           "no character writer for '.xyz' files (loaded writers take: .glb .gltf)"));
}

TEST(CliFormats, ConvertWritesTheCourseLayoutThatPlaysTheSameMotion) {
  SKIP_WITHOUT_GLTF();
  if (!fs::exists(kRiggedSimple)) GTEST_SKIP() << kRiggedSimple << " not found";
  ScratchFolder s("cli");
  const fs::path dir = s / "converted";
  const ProcessResult convert = skinningCli({"convert", kRiggedSimple.string(), "--out-dir", dir.string()});
  ASSERT_TRUE(succeeds(convert));
  EXPECT_EQ(convert.out.find("cannot represent"), std::string::npos) << convert.out;
  for (const std::string f : {"rest.obj", "rest.skel", "pose.dmat", "rootpos.dmat", "times.dmat", "W.dmat"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // The folder keeps the clip's key times and duration: no --duration needed, and
  // at the keys and between them the folder and the file give the same shape.
  const ProcessResult info = skinningCli({"info", dir.string()});
  ASSERT_TRUE(succeeds(info));
  for (const std::string t : {"0", "0.3333333333333333", "1.0333333333333334", "2.0416663959622383"}) {
    SCOPED_TRACE(t);
    ASSERT_TRUE(succeeds(skinningCli({"deform", dir.string(), "--solver", "file", "--deformer", "lbs", "--time", t,
                                      "--out", (s / "folder.obj").string()})));
    ASSERT_TRUE(succeeds(skinningCli({"deform", kRiggedSimple.string(), "--solver", "file", "--deformer", "lbs",
                                      "--time", t, "--out", (s / "file.obj").string()})));
    const Eigen::MatrixXd file = objVertices(s / "file.obj");
    EXPECT_LT(largestDistance(objVertices(s / "folder.obj"), file), 1e-5 * diagonalOf(file));
  }
  const ProcessResult exported =
      skinningCli({"export", dir.string(), "--solver", "file", "--out", (s / "a.glb").string()});
  ASSERT_TRUE(succeeds(exported));
  EXPECT_NE(exported.out.find("over 2.0416663959622383 s"), std::string::npos) << exported.out;
}

// A clip's duration is the difference of two float32 key times: the end a user
// reads off the file (2.0416667) is the clip's end, and times in messages read
// back to the same double.
TEST(CliArguments, TimesAreComparedWithinThePrecisionOfTheKeys) {
  SKIP_WITHOUT_GLTF();
  if (!fs::exists(kRiggedSimple)) GTEST_SKIP() << kRiggedSimple << " not found";
  ScratchFolder s("cli");
  const std::string out = (s / "o.obj").string();
  const ProcessResult end =
      skinningCli({"deform", kRiggedSimple.string(), "--solver", "file", "--time", "2.0416667", "--out", out});
  ASSERT_TRUE(succeeds(end));
  EXPECT_NE(end.out.find("at t = 2.0416663959622383 s of 2.0416663959622383 s"), std::string::npos) << end.out;
  EXPECT_TRUE(failsCleanly(
      skinningCli({"deform", kRiggedSimple.string(), "--solver", "file", "--time", "2.0417", "--out", out}), "deform",
      "--time 2.0417 is outside the animation, which lasts [0, 2.0416663959622383] s"));
  const ProcessResult info = skinningCli({"info", kRiggedSimple.string()});
  EXPECT_NE(info.out.find("playing:              together: the 2 clips at once (2.0416663959622383 s)"),
            std::string::npos)
      << info.out;
}

// skinning evaluate writes the three report files, one CSV row per cell and pose,
// with the command in the report; bad pose sets are errors before any work.
TEST(CliEvaluate, WritesResultsAndAReport) {
  ScratchFolder s("cli");
  const ProcessResult r =
      skinningCli({"evaluate", kDefault.string(), "--deformer", "lbs,dqs", "--poses", "stress,examples",
                   "--stress-bones", "1", "--stress-steps", "3", "--out-dir", (s / "report").string()});
  ASSERT_TRUE(succeeds(r));
  std::ifstream csv(s / "report" / "results.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 2 * ((3 + 2) + 4)) << "header, 2 deformers x (5 stress + 4 example poses)";
  std::ifstream report(s / "report" / "report.md");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("skinning evaluate"), std::string::npos);
  EXPECT_NE(text.find("| default | dqs | stress | 5 |"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(s / "report" / "results.json"));
  EXPECT_TRUE(
      failsCleanly(skinningCli({"evaluate", kDefault.string(), "--poses", "twirls", "--out-dir", (s / "bad").string()}),
                   "evaluate", "unknown pose set 'twirls'"));
  EXPECT_FALSE(fs::exists(s / "bad" / "results.csv"));
}

// The grid as an experiment file: the report folder's saved experiment.json
// reruns to the same results.csv; a deformer with two parameter sets is two
// cells; flags beside --config override it; a bad file names its line.
TEST(CliEvaluate, ExperimentFilesAndParameterSets) {
  ScratchFolder s("cli");
  ASSERT_TRUE(succeeds(
      skinningCli({"evaluate", kDefault.string(), "--deformer", "lbs,lbs(max-influences=1),dqs", "--poses", "stress",
                   "--stress-bones", "1", "--stress-steps", "3", "--no-plots", "--out-dir", (s / "flags").string()})));
  const auto read = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string flags = read(s / "flags" / "results.csv");
  EXPECT_NE(flags.find("\"lbs(max-influences=1)\""), std::string::npos);
  ASSERT_TRUE(succeeds(skinningCli({"evaluate", "--config", (s / "flags" / "experiment.json").string(), "--no-plots",
                                    "--out-dir", (s / "file").string()})));
  EXPECT_EQ(read(s / "file" / "results.csv"), flags) << "the saved experiment reruns to the same results";
  {
    std::ofstream grid(s / "grid.json");
    grid << "{\n  \"characters\": [\"" << kDefault.string() << "\"],\n"
         << "  \"deformers\": [\"lbs\", {\"name\": \"lbs\", \"parameters\": {\"max-influences\": 1}}],\n"
         << "  \"poses\": [\"stress\"], \"stress_bones\": [1], \"stress_steps\": 3\n}\n";
  }
  ASSERT_TRUE(succeeds(skinningCli({"evaluate", "--config", (s / "grid.json").string(), "--deformer", "dqs",
                                    "--no-plots", "--out-dir", (s / "override").string()})));
  const std::string overridden = read(s / "override" / "results.csv");
  EXPECT_NE(overridden.find("\"dqs\""), std::string::npos);
  EXPECT_EQ(overridden.find("\"lbs\""), std::string::npos) << "--deformer replaces the file's deformers";
  {
    std::ofstream bad(s / "bad.json");
    bad << "{\n  \"characters\": [\"x\"],\n  \"stress_step\": 3\n}\n";
  }
  EXPECT_TRUE(
      failsCleanly(skinningCli({"evaluate", "--config", (s / "bad.json").string(), "--out-dir", (s / "bad").string()}),
                   "evaluate", "bad.json:3: \"stress_step\": unknown key"));
  // Empty lists, numbers beyond a double and a folder or FIFO as the file are errors naming the file and line.
  for (const auto& [content, message] : std::vector<std::pair<std::string, std::string>>{
           {"{\n  \"characters\": [\"x\"],\n  \"poses\": []\n}\n", "empty.json:3: \"poses\": is empty"},
           {"{\n  \"characters\": [\"x\"],\n  \"deformers\": []\n}\n", "empty.json:3: \"deformers\": is empty"},
           {"{\n  \"characters\": [\"x\"],\n  \"stress_steps\": 1e400\n}\n",
            "empty.json:3: the number 1e400 does not fit a double"}}) {
    std::ofstream(s / "empty.json", std::ios::trunc) << content;
    EXPECT_TRUE(failsCleanly(
        skinningCli({"evaluate", "--config", (s / "empty.json").string(), "--out-dir", (s / "empty").string()}),
        "evaluate", message));
  }
  EXPECT_TRUE(failsCleanly(skinningCli({"evaluate", "--config", s.path().string(), "--out-dir", (s / "dir").string()}),
                           "evaluate", "is a directory, expected a file"));
  ASSERT_EQ(::mkfifo((s / "fifo.json").c_str(), 0600), 0);
  EXPECT_TRUE(failsCleanly(skinningCli({"evaluate", "--config", "/dev/zero", "--out-dir", (s / "zero").string()}),
                           "evaluate",
                           "/dev/zero: is not a regular file (a pipe or device) and gives more than 256 MiB"));
  // A FIFO nobody writes to reads as empty at once (it used to block forever).
  EXPECT_TRUE(failsCleanly(
      skinningCli({"evaluate", "--config", (s / "fifo.json").string(), "--out-dir", (s / "fifo").string()}), "evaluate",
      "fifo.json"));
}
