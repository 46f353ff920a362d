#pragma once
// What the Python module needs of a host (see app/cli/main.cpp for the CLI's):
// the one PluginManager of the process, Python exception and warning classes,
// and `call`, which runs a piece of core code with every C++ exception turned
// into a skinning::Error and the framework's warnings turned into Python
// warnings.
#include <cxxabi.h>

#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <pybind11/pybind11.h>

#include "skinning/error.h"
#include "skinning/plugin/interfaces.h"
#include "skinning/plugin/plugin_manager.h"

namespace skinning::python {

namespace py = pybind11;

// The module's PluginManager: created and loaded from the default search path
// (PluginManager::loadDefaultPaths, as the CLI does) on the first call, which
// must hold the GIL (the GIL serialises the first use). Every Python object that
// holds something a plugin made (a Session, a Character whose animation may come
// from a reader plugin) keeps this shared_ptr, so the plugin libraries stay
// loaded until the last of them is gone; the module's own reference is released
// at process exit.
std::shared_ptr<PluginManager> pluginManager();

// The Python classes skinning.Error (RuntimeError), skinning.FileError and
// skinning.Cancelled (both skinning.Error) and skinning.Warning (UserWarning).
struct PythonClasses {
  PyObject* error = nullptr;
  PyObject* fileError = nullptr;
  PyObject* cancelled = nullptr;
  PyObject* warning = nullptr;
};
// Creates the classes, adds them to `m`, registers the exception translator,
// installs the warning sink and notes the main thread.
void registerErrorsAndWarnings(py::module_& m);
const PythonClasses& pythonClasses();

// Collects the warnings skinning::warn reports on this thread while it lives
// (the sink installed by registerErrorsAndWarnings writes the others to stderr).
class WarningScope {
 public:
  WarningScope();
  ~WarningScope();
  WarningScope(const WarningScope&) = delete;
  WarningScope& operator=(const WarningScope&) = delete;
  // Issues the collected warnings as skinning.Warning (GIL held). Throws
  // py::error_already_set when a warning filter turns one into an exception.
  void emit();

 private:
  std::vector<std::string> warnings_;
  std::vector<std::string>* previous_;
};

// True on a thread other than the main thread once the interpreter has begun
// to finalise (daemon threads may still run then).
bool interpreterFinalizing();

// Takes the GIL back after PyEval_SaveThread. A thread that comes back while the
// interpreter finalises (a daemon thread still inside the module at exit) is
// parked for good instead, as CPython 3.14 does: the alternative, CPython
// <= 3.13's pthread_exit, would unwind through C++ frames and plugins that
// catch everything, which aborts the process. The GIL is released and retaken
// explicitly, not by a destructor (gil_scoped_release), for the same reason.
void restoreThread(PyThreadState* state);

// Runs f() (with the GIL released when `releaseGil`), converting whatever it
// throws, except pybind11's own exceptions, into a skinning::Error with
// currentExceptionMessage()'s text (skinning::Error and its subclasses pass
// through); then issues the warnings f() caused and rethrows its exception. f
// must not touch Python objects when the GIL is released.
template <class F>
auto call(bool releaseGil, F&& f) -> std::invoke_result_t<F&> {
  using R = std::invoke_result_t<F&>;
  WarningScope warnings;
  std::exception_ptr error;
  std::optional<std::conditional_t<std::is_void_v<R>, bool, R>> result;
  {
    PyThreadState* state = releaseGil ? PyEval_SaveThread() : nullptr;
    try {
      if constexpr (std::is_void_v<R>) {
        f();
        result.emplace(true);
      } else {
        result.emplace(f());
      }
    } catch (const abi::__forced_unwind&) {
      throw;  // thread cancellation must unwind
    } catch (const py::error_already_set&) {
      error = std::current_exception();
    } catch (const py::builtin_exception&) {
      error = std::current_exception();
    } catch (const Error&) {
      error = std::current_exception();
    } catch (...) {
      error = std::make_exception_ptr(Error(currentExceptionMessage()));
    }
    if (state) restoreThread(state);
  }
  warnings.emit();
  if (error) std::rethrow_exception(error);
  if constexpr (!std::is_void_v<R>) return std::move(*result);
}

// A Python progress callable for solve_weights / bind: progress(fraction, stage)
// returning False (not None) asks the method to stop. Also checks for signals
// (Ctrl-C), so a long solve can be interrupted. Build and finish it with the GIL
// held; callback() is called by the method with the GIL released.
class ProgressBridge {
 public:
  explicit ProgressBridge(py::object callable);
  ProgressCallback callback();
  // Rethrows the exception the callable (or a signal handler) raised, if any.
  void rethrowPending();

 private:
  py::object callable_;
  std::exception_ptr pending_;
};

}  // namespace skinning::python
