#pragma once
// The comparison pipeline every host drives: one character, shared (never
// copied) by every session made from it; the default method of every step; the
// rule that a solver using the character's own weights needs no handles; and a
// cache of handles and weights by method, so that views, evaluation cells and
// Python sessions that share a step compute it once.
//
//   auto bench = Workbench::create(registry, std::make_shared<const Character>(loadCharacter(registry, path)));
//   MethodSet setup = bench->resolve({{}, {"bbw", {"order=2"}}, {"dqs", {}}});  // defaults filled in, checked
//   std::unique_ptr<Session> s = bench->session(setup);                    // handles, weights, bound
//   s->deform(pose, V);
//
// The CLI, the viewer, the Python module and `skinning evaluate` all make their
// sessions here, so the same methods give the same numbers in each of them.
//
// Thread safety: every member may be called from several threads at once. Two
// threads asking for the same handles or weights wait for one computation; a
// computation cancelled by its thread's progress callback is redone by a thread
// that still wants it. The sessions themselves are not shared between threads.
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "skinning/session.h"

namespace skinning {

// The three methods of one pipeline. Empty names are filled in by resolve().
struct MethodSet {
  MethodChoice handles;  // empty after resolve() when no step uses handles
  MethodChoice solver;
  MethodChoice deformer;
};

// The defaults, in one place.
inline constexpr const char* kDefaultWeightSolver = "harmonic";
inline constexpr const char* kDefaultDeformer = "lbs";
// The handle selector used when none is named: the reference handles of a
// dataset folder that has a handles.dmat ("file"), else "cylinder".
std::string defaultHandleSelector(const Character& character);

// The text that identifies a method with all of its parameters, defaults
// included, in declaration order ("lbs(max-influences=8)"); numbers as the
// shortest text that reads back exactly, so two choices have the same key
// exactly when they create the same method. Throws Error for unknown names or parameters.
std::string methodKey(const Registry& registry, const char* kind, const MethodChoice& method);

class Workbench : public std::enable_shared_from_this<Workbench> {
 public:
  static std::shared_ptr<Workbench> create(const Registry& registry, std::shared_ptr<const Character> character);

  const Registry& registry() const { return registry_; }
  const Character& character() const { return *character_; }
  const std::shared_ptr<const Character>& sharedCharacter() const { return character_; }

  // `setup` with every empty name replaced by its default: handles by
  // defaultHandleSelector when the solver uses them (a solver with
  // Capabilities::usesCharacterWeights gets no handles unless some are named),
  // the solver by kDefaultWeightSolver, the deformer by kDefaultDeformer. Every
  // name and parameter is checked (Error) before any work starts.
  MethodSet resolve(MethodSet setup) const;
  // Whether `solver` reads handles (false for one using the character's weights).
  bool solverUsesHandles(const MethodChoice& solver) const;

  // The handles of `selector` (name required), computed once.
  HandlesResult handles(const MethodChoice& selector);
  // The weights of `solver` from the handles of `selector` (ignored, and may be
  // empty, for a solver that uses the character's weights), computed once.
  // Reused weights call progress(1, "weights reused") once: false cancels.
  WeightsResult weights(const MethodChoice& selector, const MethodChoice& solver,
                        const ProgressCallback& progress = {});

  // An empty session on this workbench: its selectHandles and solveWeights by
  // method go through the cache.
  std::unique_ptr<Session> session();
  struct Progress {
    ProgressCallback weights, bind;
  };
  // A session with the resolved setup's handles and weights set and its deformer
  // bound.
  std::unique_ptr<Session> session(const MethodSet& setup, const Progress& progress = {});
  // The same with handles and weights only (setup.deformer is not used).
  std::unique_ptr<Session> weightedSession(const MethodSet& setup, const ProgressCallback& progress = {});

 private:
  Workbench(const Registry& registry, std::shared_ptr<const Character> character);
  template <class T, class Compute>
  StepResult<T> cached(std::map<std::string, std::shared_future<StepResult<T>>>& cache, const std::string& key,
                       Compute&& compute);

  const Registry& registry_;
  std::shared_ptr<const Character> character_;
  std::mutex mutex_;
  std::map<std::string, std::shared_future<HandlesResult>> handles_;
  std::map<std::string, std::shared_future<WeightsResult>> weights_;
};

}  // namespace skinning
