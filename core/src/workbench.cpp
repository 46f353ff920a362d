#include "skinning/workbench.h"

#if defined(__GLIBCXX__)
#include <cxxabi.h>
#endif

#include <charconv>

#include "skinning/error.h"

namespace skinning {

std::string defaultHandleSelector(const Character& character) {
  std::error_code ec;
  return std::filesystem::is_regular_file(character.handlesPath(), ec) ? "file" : "cylinder";
}

namespace {

template <class Interface>
std::string keyOf(const PluginList<Interface>& list, const char* kind, const MethodChoice& method) {
  const ParameterSet parameters = list.parameters(method.name, method.parameters, kind);
  std::string key = method.name + "(";
  bool first = true;
  for (const ParameterSpec& spec : parameters.specs()) {
    key += (first ? "" : ",") + spec.name + "=";
    first = false;
    if (spec.type == ParameterType::Number) {
      char buffer[64];
      const auto end = std::to_chars(buffer, buffer + sizeof buffer, parameters.number(spec.name));
      key.append(buffer, end.ptr);  // shortest text that reads back exactly
    } else {
      key += parameters.toText(spec.name);
    }
  }
  return key + ")";
}

}  // namespace

std::string methodKey(const Registry& registry, const char* kind, const MethodChoice& method) {
  const std::string k = kind;
  if (k == "handle selector") return keyOf(registry.handleSelectors, kind, method);
  if (k == "weight solver") return keyOf(registry.weightSolvers, kind, method);
  if (k == "deformer") return keyOf(registry.deformers, kind, method);
  throw Error("methodKey: unknown kind '" + k + "'");
}

std::shared_ptr<Workbench> Workbench::create(const Registry& registry, std::shared_ptr<const Character> character) {
  if (!character) throw Error("Workbench: no character");
  return std::shared_ptr<Workbench>(new Workbench(registry, std::move(character)));
}

Workbench::Workbench(const Registry& registry, std::shared_ptr<const Character> character)
    : registry_(registry), character_(std::move(character)) {}

bool Workbench::solverUsesHandles(const MethodChoice& solver) const {
  return !ignoresHandles(
      registry_.weightSolvers.get(solver.name.empty() ? kDefaultWeightSolver : solver.name, "weight solver")
          .capabilities);
}

MethodSet Workbench::resolve(MethodSet setup) const {
  if (setup.solver.name.empty()) setup.solver.name = kDefaultWeightSolver;
  if (setup.handles.name.empty() && solverUsesHandles(setup.solver))
    setup.handles.name = defaultHandleSelector(*character_);
  if (setup.handles.name.empty() && !setup.handles.parameters.empty())
    throw Error("handle parameters given, but weight solver '" + setup.solver.name +
                "' reads no handles (it uses the character's own weights or fits its examples) and no handle selector "
                "is named");
  if (setup.deformer.name.empty()) setup.deformer.name = kDefaultDeformer;
  if (!setup.handles.name.empty()) methodKey(registry_, "handle selector", setup.handles);
  methodKey(registry_, "weight solver", setup.solver);
  methodKey(registry_, "deformer", setup.deformer);
  return setup;
}

template <class T, class Compute>
StepResult<T> Workbench::cached(std::map<std::string, std::shared_future<StepResult<T>>>& cache, const std::string& key,
                                Compute&& compute) {
  for (;;) {
    std::promise<StepResult<T>> promise;
    std::shared_future<StepResult<T>> future;
    bool mine = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (auto found = cache.find(key); found != cache.end()) {
        future = found->second;
      } else {
        future = promise.get_future().share();
        cache.emplace(key, future);
        mine = true;
      }
    }
    if (mine) {
      auto forget = [&] {
        std::lock_guard<std::mutex> lock(mutex_);
        cache.erase(key);  // a failed step is tried again by the next request
      };
      try {
        StepResult<T> result = compute();
        promise.set_value(result);
        return result;
#if defined(__GLIBCXX__)
      } catch (const abi::__forced_unwind&) {
        forget();
        promise.set_exception(std::make_exception_ptr(Cancelled()));
        throw;
#endif
      } catch (...) {
        forget();
        promise.set_exception(std::current_exception());
        throw;
      }
    }
    try {
      StepResult<T> result = future.get();
      result.reused = true;
      return result;
    } catch (const Cancelled&) {
      // The thread computing it was cancelled; this one still wants it.
    }
  }
}

HandlesResult Workbench::handles(const MethodChoice& selector) {
  const std::string key = methodKey(registry_, "handle selector", selector);
  return cached(handles_, key, [&] { return computeHandles(registry_, *character_, selector); });
}

WeightsResult Workbench::weights(const MethodChoice& selector, const MethodChoice& solver,
                                 const ProgressCallback& progress) {
  const bool usesHandles = solverUsesHandles(solver);
  if (usesHandles && selector.name.empty())
    throw Error("weight solver '" + solver.name + "' needs handles: name a handle selector");
  const std::string key = (usesHandles ? methodKey(registry_, "handle selector", selector) : std::string("-")) + "|" +
                          methodKey(registry_, "weight solver", solver);
  WeightsResult result = cached(weights_, key, [&] {
    std::shared_ptr<const Eigen::VectorXi> H;
    if (usesHandles) H = handles(selector).value;
    return computeWeights(registry_, *character_, solver, std::move(H), progress);
  });
  // Reused weights still report their (finished) progress, and a caller that
  // cancels gets Cancelled as from a solve.
  if (result.reused && progress && !progress(1.0, "weights reused")) throw Cancelled();
  return result;
}

std::unique_ptr<Session> Workbench::session() { return std::make_unique<Session>(shared_from_this()); }

std::unique_ptr<Session> Workbench::weightedSession(const MethodSet& requested, const ProgressCallback& progress) {
  const MethodSet setup = resolve(requested);
  auto s = session();
  if (!setup.handles.name.empty()) s->setHandles(handles(setup.handles));
  s->setWeights(weights(setup.handles, setup.solver, progress));
  return s;
}

std::unique_ptr<Session> Workbench::session(const MethodSet& requested, const Progress& progress) {
  const MethodSet setup = resolve(requested);
  auto s = weightedSession(setup, progress.weights);
  s->bindDeformer(setup.deformer, progress.bind);
  return s;
}

}  // namespace skinning
