// Plugin loading: the registry, the version check and the refusal of broken
// libraries with a message naming the file and the reason, the search path.
//
// The test plugins (tests/core/test_plugins/) are built into a test-only
// directory, SKINNING_TEST_PLUGIN_DIR, which the real tools never search.
#include <gtest/gtest.h>

#include <pthread.h>
#include <cstdlib>

#include "core_test_util.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/session.h"
#include "skinning/synthetic.h"

using namespace skinning;
using skinning::test::ScratchFolder;
using skinning::test::throwsError;
namespace fs = std::filesystem;

namespace {

const fs::path kTestPlugins = SKINNING_TEST_PLUGIN_DIR;

fs::path testPlugin(const std::string& name) { return kTestPlugins / ("skinning_plugin_test_" + name + ".so"); }

const PluginLoadFailure* failureFor(const PluginManager& m, const std::string& fileName) {
  for (const auto& f : m.failures())
    if (fs::path(f.file).filename() == fileName) return &f;
  return nullptr;
}

bool contains(const std::string& text, const std::string& fragment) { return text.find(fragment) != std::string::npos; }

// Sets an environment variable for the lifetime of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) previous_ = old, hadValue_ = true;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (hadValue_)
      ::setenv(name_, previous_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string previous_;
  bool hadValue_ = false;
};

}  // namespace

TEST(PluginLoading, TestPluginsWereBuilt) {
  for (const char* name : {"good", "good_twin", "mismatch", "noentry", "throwing"})
    EXPECT_TRUE(fs::exists(testPlugin(name))) << testPlugin(name);
  EXPECT_NE(fs::weakly_canonical(kTestPlugins), fs::weakly_canonical(SKINNING_PLUGIN_OUTPUT_DIR))
      << "test plugins must stay out of the real plugin directory";
}

TEST(PluginLoading, DirectoryRefusesBadLibrariesAndKeepsTheGoodOne) {
  PluginManager m;
  m.loadDirectory(kTestPlugins);

  // The good one: every method registered, with the file it came from.
  ASSERT_EQ(m.libraries().size(), 1u) << ::testing::PrintToString(m.libraries());
  EXPECT_EQ(fs::path(m.libraries()[0]).filename(), "skinning_plugin_test_good.so");
  const auto* selector = m.registry().handleSelectors.find("test_constant");
  ASSERT_NE(selector, nullptr);
  EXPECT_EQ(fs::path(selector->library).filename(), "skinning_plugin_test_good.so");
  EXPECT_EQ(selector->description, "Test: every vertex is a handle of one bone");
  ASSERT_EQ(selector->parameters.size(), 1u);
  EXPECT_EQ(selector->parameters[0].name, "bone");
  ASSERT_NE(m.registry().weightSolvers.find("test_first_bone"), nullptr);
  const auto* deformer = m.registry().deformers.find("test_rest");
  ASSERT_NE(deformer, nullptr);
  EXPECT_TRUE(deformer->capabilities.needsExamples);

  // Four refusals, each naming the file and the reason.
  EXPECT_EQ(m.failures().size(), 4u);
  const auto* mismatch = failureFor(m, "skinning_plugin_test_mismatch.so");
  ASSERT_NE(mismatch, nullptr);
  EXPECT_EQ(mismatch->file, testPlugin("mismatch").string());
  EXPECT_EQ(mismatch->reason, "built against plugin API version " + std::to_string(SKINNING_PLUGIN_API_VERSION + 1) +
                                  ", this program uses version " + std::to_string(SKINNING_PLUGIN_API_VERSION) +
                                  ": rebuild the plugin");

  const auto* noentry = failureFor(m, "skinning_plugin_test_noentry.so");
  ASSERT_NE(noentry, nullptr);
  EXPECT_EQ(noentry->reason, "not a skinning plugin: no exported 'skinning_plugin_entry' function");

  const auto* twin = failureFor(m, "skinning_plugin_test_good_twin.so");
  ASSERT_NE(twin, nullptr);
  EXPECT_TRUE(
      contains(twin->reason, "handle selector 'test_constant' is already provided by " + testPlugin("good").string()))
      << twin->reason;
  EXPECT_EQ(m.registry().handleSelectors.find("test_twin_only"), nullptr) << "a refused library adds nothing";

  const auto* throwing = failureFor(m, "skinning_plugin_test_throwing.so");
  ASSERT_NE(throwing, nullptr);
  EXPECT_EQ(throwing->reason, "registration failed: deliberate failure while registering");
  EXPECT_EQ(m.registry().handleSelectors.find("test_throwing_selector"), nullptr);

  EXPECT_EQ(m.registry().handleSelectors.all().size(), 1u);
  EXPECT_EQ(m.registry().weightSolvers.all().size(), 1u);
  EXPECT_EQ(m.registry().deformers.all().size(), 1u);
}

TEST(PluginLoading, LoadedMethodsWork) {
  PluginManager m;
  ASSERT_TRUE(m.loadLibrary(testPlugin("good")));
  const SyntheticCharacter tube = makeTube();
  {
    auto selector = m.registry().handleSelectors.create("test_constant", {"bone=2"}, "handle selector");
    const Eigen::VectorXi H = selector->select(tube.character);
    ASSERT_EQ(H.size(), tube.character.mesh.vertexCount());
    EXPECT_EQ(H.minCoeff(), 2);
    EXPECT_EQ(H.maxCoeff(), 2);
    // An error thrown inside the library reaches the host as a skinning::Error.
    auto bad = m.registry().handleSelectors.create("test_constant", {"bone=99"}, "handle selector");
    EXPECT_TRUE(throwsError([&] { bad->select(tube.character); }, "test_constant: no bone 99"));
  }
  EXPECT_TRUE(throwsError([&] { m.registry().handleSelectors.create("test_constant", {"bnoe=1"}, "handle selector"); },
                          "unknown parameter 'bnoe' (known: bone)"));
  EXPECT_TRUE(throwsError([&] { m.registry().handleSelectors.create("test_constant", {"bone=-1"}, "handle selector"); },
                          "outside [0, 1000]"));
  EXPECT_TRUE(throwsError([&] { m.registry().deformers.get("lbs", "deformer"); },
                          "no deformer plugin named 'lbs' (loaded: test_rest)"));
}

TEST(PluginLoading, SingleLibraryRefusalsReturnFalse) {
  PluginManager m;
  EXPECT_FALSE(m.loadLibrary(testPlugin("mismatch")));
  EXPECT_FALSE(m.loadLibrary(testPlugin("noentry")));
  EXPECT_FALSE(m.loadLibrary(kTestPlugins / "skinning_plugin_test_absent.so"));
  ASSERT_EQ(m.failures().size(), 3u);
  EXPECT_TRUE(contains(m.failures()[2].reason, "cannot load: ")) << m.failures()[2].reason;
  EXPECT_TRUE(contains(m.failures()[2].file, "skinning_plugin_test_absent.so"));
  EXPECT_TRUE(m.libraries().empty());
  // The very same file twice: the second is skipped silently.
  EXPECT_TRUE(m.loadLibrary(testPlugin("good")));
  EXPECT_FALSE(m.loadLibrary(testPlugin("good")));
  EXPECT_EQ(m.failures().size(), 3u);
  EXPECT_EQ(m.libraries().size(), 1u);
}

TEST(PluginLoading, GarbageFileNamedLikeAPluginIsRefusedAndOtherFilesAreIgnored) {
  ScratchFolder dir;
  dir.write("skinning_plugin_garbage.so", "this is not an ELF file");
  fs::copy_file(testPlugin("good"), dir.path() / "libnot_a_plugin_name.so");
  fs::copy_file(testPlugin("good"), dir.path() / "skinning_plugin_copy.so.bak");
  PluginManager m;
  m.loadDirectory(dir.path());
  EXPECT_TRUE(m.libraries().empty());
  ASSERT_EQ(m.failures().size(), 1u);
  EXPECT_EQ(fs::path(m.failures()[0].file).filename(), "skinning_plugin_garbage.so");
  EXPECT_TRUE(contains(m.failures()[0].reason, "not an ELF shared library")) << m.failures()[0].reason;
  // A directory that does not exist loads nothing and does not throw.
  EXPECT_NO_THROW(m.loadDirectory(dir.path() / "missing"));
}

TEST(PluginSearchPath, EnvironmentDirectoriesComeFirstInOrder) {
  ScopedEnv env("SKINNING_PLUGIN_PATH", "/opt/a:/opt/b::/opt/c:");
  const auto dirs = PluginManager::defaultSearchPath();
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  ASSERT_EQ(dirs.size(), 7u) << ::testing::PrintToString(dirs);
  EXPECT_EQ(dirs[0], "/opt/a");
  EXPECT_EQ(dirs[1], "/opt/b");
  EXPECT_EQ(dirs[2], "/opt/c");  // empty entries are skipped
  EXPECT_EQ(dirs[3], exe.parent_path() / "plugins");
  EXPECT_EQ(dirs[4], exe.parent_path());
  // The installed layout: <libdir>/skinning/plugins beside libskinning_core.so.
  EXPECT_EQ(dirs[5], PluginManager::coreLibraryDirectory() / "skinning" / "plugins");
  EXPECT_TRUE(fs::exists(PluginManager::coreLibraryDirectory() / "libskinning_core.so"))
      << PluginManager::coreLibraryDirectory();
  EXPECT_EQ(dirs[6], fs::path(SKINNING_PLUGIN_OUTPUT_DIR));
}

TEST(PluginSearchPath, WithoutTheVariableTheExecutableDirectoryComesFirst) {
  ScopedEnv env("SKINNING_PLUGIN_PATH", "");
  ::unsetenv("SKINNING_PLUGIN_PATH");
  const auto dirs = PluginManager::defaultSearchPath();
  ASSERT_EQ(dirs.size(), 4u);
  EXPECT_EQ(dirs[0], fs::read_symlink("/proc/self/exe").parent_path() / "plugins");
}

TEST(PluginSearchPath, LoadDefaultPathsUsesTheVariableAndTheFirstCopyWins) {
  ScratchFolder first;
  fs::copy_file(testPlugin("good"), first.path() / "skinning_plugin_test_good.so");
  // The test directory is named twice: it must be searched once.
  ScopedEnv env("SKINNING_PLUGIN_PATH",
                first.path().string() + ":" + kTestPlugins.string() + ":" + kTestPlugins.string() + "/");
  PluginManager m;
  m.loadDefaultPaths();
  const auto* selector = m.registry().handleSelectors.find("test_constant");
  ASSERT_NE(selector, nullptr);
  EXPECT_EQ(fs::path(selector->library).parent_path(), first.path()) << selector->library;
  // The refusals of the test directory, once each; the second copy of the good
  // plugin is reported as shadowed by the first, which is named as the one used.
  int mismatchCount = 0, shadowedCount = 0;
  for (const auto& f : m.failures()) {
    if (fs::path(f.file).filename() == "skinning_plugin_test_mismatch.so") ++mismatchCount;
    if (fs::path(f.file).filename() == "skinning_plugin_test_good.so") {
      ++shadowedCount;
      EXPECT_EQ(fs::path(f.file).parent_path(), kTestPlugins);
      EXPECT_TRUE(contains(f.reason, "shadowed")) << f.reason;
      EXPECT_TRUE(contains(f.reason, (first.path() / "skinning_plugin_test_good.so").string() +
                                         " (earlier on the "
                                         "search path), which is the one used"))
          << f.reason;
    }
  }
  EXPECT_EQ(shadowedCount, 1);
  EXPECT_EQ(mismatchCount, 1);
}

// ---- the registry on its own (what plugin tests call directly) ----------------

namespace {
class NullDeformer : public Deformer {
 public:
  void bind(const BindInput&, const ProgressCallback&) override {}
  void deform(const SkeletonPose&, Eigen::MatrixXd& V) override { V.resize(0, 3); }
};
DeformerInfo nullDeformer(const std::string& name) {
  DeformerInfo info;
  info.name = name;
  info.parameters = {ParameterSpec::number("alpha", 0.5, 0, 1, "a number")};
  info.create = [](const ParameterSet& p) {
    EXPECT_EQ(p.number("alpha"), 0.25);
    return std::make_unique<NullDeformer>();
  };
  return info;
}
}  // namespace

TEST(Registry, AddFindGetAndCreate) {
  Registry r;
  r.currentLibrary = "libx.so";
  r.add(nullDeformer("a"));
  r.add(nullDeformer("b"));
  ASSERT_NE(r.deformers.find("b"), nullptr);
  EXPECT_EQ(r.deformers.find("b")->library, "libx.so");
  EXPECT_EQ(r.deformers.find("c"), nullptr);
  EXPECT_EQ(r.deformers.get("a", "deformer").name, "a");
  EXPECT_TRUE(throwsError([&] { r.deformers.get("c", "deformer"); }, "no deformer plugin named 'c' (loaded: a, b)"));
  EXPECT_TRUE(throwsError([&] { r.weightSolvers.get("h", "weight solver"); }, "(loaded: none)"));
  EXPECT_NE(r.deformers.create("a", {"alpha=0.25"}, "deformer"), nullptr);
  EXPECT_EQ(r.deformers.find("a")->defaults().number("alpha"), 0.5);
}

TEST(Registry, DuplicatesAndMissingFactoriesAreRefused) {
  Registry r;
  r.add(nullDeformer("a"));
  EXPECT_TRUE(throwsError([&] { r.add(nullDeformer("a")); }, "duplicate deformer plugin 'a'"));
  DeformerInfo noFactory;
  noFactory.name = "empty";
  EXPECT_TRUE(throwsError([&] { r.add(noFactory); }, "deformer plugin 'empty' has no factory"));
  EXPECT_EQ(r.deformers.all().size(), 1u);
}

// An interrupted copy leaves a truncated library behind; mapping it would crash
// the host with SIGBUS on first use. It must be refused before dlopen, whether
// cut in its segments (20 000 bytes) or only in its trailing section headers (90%).
TEST(PluginLoading, TruncatedLibrariesAreRefusedBeforeMapping) {
  ScratchFolder dir;
  const std::string whole = skinning::test::readFile(testPlugin("good"));
  ASSERT_GT(whole.size(), 40000u);
  dir.write("skinning_plugin_cut_early.so", whole.substr(0, 20000));
  dir.write("skinning_plugin_cut_late.so", whole.substr(0, whole.size() * 9 / 10));
  dir.write("skinning_plugin_cut_header.so", whole.substr(0, 40));
  PluginManager m;
  m.loadDirectory(dir.path());
  EXPECT_TRUE(m.libraries().empty());
  ASSERT_EQ(m.failures().size(), 3u);
  for (const auto& f : m.failures()) EXPECT_TRUE(contains(f.reason, "truncated")) << f.file << ": " << f.reason;
  EXPECT_EQ(checkElfLibrary(testPlugin("good")), "");
}

// A thread that is cancelled inside a plugin call (pthread_exit from a progress
// callback, which is how Python ends daemon threads at exit) unwinds through
// Session: the host's fault handling must let that unwinding pass instead of
// turning it into an Error (which aborts the process: "exception not rethrown").
TEST(PluginLoading, AThreadCancelledInAProgressCallbackUnwindsThroughTheSession) {
  PluginManager m;
  m.loadDirectory(kTestPlugins);
  ASSERT_NE(m.registry().weightSolvers.find("test_first_bone"), nullptr);
  const Character character = makeTube().character;
  struct Job {
    PluginManager* plugins;
    const Character* character;
    bool reachedCallback = false, returned = false;
  } job{&m, &character};
  pthread_t thread;
  ASSERT_EQ(pthread_create(
                &thread, nullptr,
                [](void* argument) -> void* {
                  auto* j = static_cast<Job*>(argument);
                  Session session(j->plugins->registry(), *j->character);
                  session.setHandles(Eigen::VectorXi::Zero(j->character->mesh.vertexCount()));
                  session.solveWeights({"test_first_bone", {}}, [j](double, std::string_view) -> bool {
                    j->reachedCallback = true;
                    pthread_exit(nullptr);
                  });
                  j->returned = true;
                  return nullptr;
                },
                &job),
            0);
  ASSERT_EQ(pthread_join(thread, nullptr), 0);
  EXPECT_TRUE(job.reachedCallback);
  EXPECT_FALSE(job.returned);
}
