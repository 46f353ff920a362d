#include "test_data.h"

#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>

#include "skinning/error.h"
#include "skinning/plugin/plugin_manager.h"
#include "skinning/session.h"

namespace skinning::test {
namespace fs = std::filesystem;

fs::path sharedDataDir() {
  if (const char* env = std::getenv("SKINNING_SHARED_DATA"); env && *env) return env;
  return SKINNING_DEFAULT_SHARED_DATA;
}

fs::path projectDataDir() { return SKINNING_PROJECT_DATA; }

std::vector<std::string> availableDatasets() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(sharedDataDir(), ec))
    if (fs::exists(e.path() / "rest.obj")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

namespace {
std::mutex& cacheMutex() {
  static std::mutex m;
  return m;
}
}  // namespace

const Character* dataset(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Character>> cache;
  std::lock_guard<std::mutex> lock(cacheMutex());
  auto it = cache.find(name);
  if (it != cache.end()) return it->second.get();
  const fs::path dir = sharedDataDir() / name;
  std::unique_ptr<Character> loaded;
  if (fs::exists(dir / "rest.obj")) loaded = std::make_unique<Character>(Character::load(dir));
  return (cache[name] = std::move(loaded)).get();
}

const Eigen::VectorXi& referenceHandles(const std::string& name) {
  static std::map<std::string, Eigen::VectorXi> cache;
  const Character* c = dataset(name);
  if (!c) throw std::runtime_error("dataset " + name + " not present");
  std::lock_guard<std::mutex> lock(cacheMutex());
  auto it = cache.find(name);
  if (it == cache.end())
    it = cache.emplace(name, loadHandles(c->handlesPath(), c->mesh.vertexCount(), c->skeleton.boneCount())).first;
  return it->second;
}

Eigen::MatrixXd solverWeights(const Character& c, const Eigen::VectorXi& handles, const std::string& solver,
                              const std::vector<std::string>& parameters) {
  static PluginManager plugins;  // lives until exit: solvers it made may be cached by callers
  static std::once_flag loaded;
  std::call_once(loaded, [] { plugins.loadDefaultPaths(); });
  if (!plugins.registry().weightSolvers.find(solver)) {
    std::string path;
    for (const auto& dir : PluginManager::defaultSearchPath()) path.append(" ").append(dir.string());
    throw Error("solverWeights: no weight solver plugin '" + solver + "' on the plugin search path:" + path);
  }
  Session session(plugins.registry(), c);
  session.setHandles(handles);
  session.solveWeights({solver, parameters});
  return session.weights();
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace skinning::test
