#include "host.h"

#include <chrono>
#include <iostream>
#include <thread>

namespace skinning::python {
namespace {

PythonClasses classes;

// The warnings of the calling thread go to its innermost WarningScope.
thread_local std::vector<std::string>* threadWarnings = nullptr;

// A Python str of `text`, invalid UTF-8 (a file name in another encoding)
// replaced rather than failing; nullptr with a Python error set if even that fails.
PyObject* text(const std::string& s) {
  return PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "replace");
}

void setError(PyObject* type, const char* message) {
  PyObject* value = text(message);
  if (!value) return;  // the decoding error stays set
  PyErr_SetObject(type, value);
  Py_DECREF(value);
}

}  // namespace

// The thread that finalises the interpreter (the main thread) may go on calling
// the module, from __del__ methods, say; the others may not take the GIL.
unsigned long mainThread = 0;

bool interpreterFinalizing() {
#if PY_VERSION_HEX >= 0x030D0000
  const bool finalizing = Py_IsFinalizing() != 0;
#else
  const bool finalizing = _Py_IsFinalizing() != 0;
#endif
  return finalizing && PyThread_get_thread_ident() != mainThread;
}

void restoreThread(PyThreadState* state) {
  if (interpreterFinalizing())
    for (;;) std::this_thread::sleep_for(std::chrono::hours(1));  // the process is exiting
  PyEval_RestoreThread(state);
}

std::shared_ptr<PluginManager> pluginManager() {
  // Created on first use (not at import), so a script may set
  // SKINNING_PLUGIN_PATH before its first call. The function-local static is
  // destroyed at process exit, after the interpreter has finalised; objects that
  // are still alive then keep the manager through their own shared_ptr.
  static std::shared_ptr<PluginManager> manager;
  if (!manager) {
    auto m = std::make_shared<PluginManager>();
    call(false, [&] { m->loadDefaultPaths(); });
    manager = std::move(m);
  }
  return manager;
}

const PythonClasses& pythonClasses() { return classes; }

void registerErrorsAndWarnings(py::module_& m) {
  mainThread = py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  // The classes live as long as the process (one reference each, never released).
  classes.error =
      PyErr_NewExceptionWithDoc("skinning.Error",
                                "Any failure of the framework: a bad file, parameter or array, a plugin that failed. "
                                "The message is the C++ skinning::Error's what().",
                                PyExc_RuntimeError, nullptr);
  if (!classes.error) throw py::error_already_set();
  classes.fileError = PyErr_NewExceptionWithDoc(
      "skinning.FileError", "An Error located in a file; attributes `file` (str) and `line` (int, 0 if none).",
      classes.error, nullptr);
  if (!classes.fileError) throw py::error_already_set();
  classes.cancelled = PyErr_NewExceptionWithDoc(
      "skinning.Cancelled", "A method stopped because its progress callback returned False.", classes.error, nullptr);
  if (!classes.cancelled) throw py::error_already_set();
  classes.warning =
      PyErr_NewExceptionWithDoc("skinning.Warning", "A non-fatal problem reported by the framework (skinning::warn).",
                                PyExc_UserWarning, nullptr);
  if (!classes.warning) throw py::error_already_set();
  m.attr("Error") = py::handle(classes.error);
  m.attr("FileError") = py::handle(classes.fileError);
  m.attr("Cancelled") = py::handle(classes.cancelled);
  m.attr("Warning") = py::handle(classes.warning);

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileError& e) {
      // An instance with the attributes set; if building it fails, the class alone.
      PyObject* message = text(e.what());
      PyObject* file = text(e.file());
      PyObject* line = PyLong_FromLong(e.line());
      PyObject* instance = message ? PyObject_CallOneArg(classes.fileError, message) : nullptr;
      if (instance && file && line && PyObject_SetAttrString(instance, "file", file) == 0 &&
          PyObject_SetAttrString(instance, "line", line) == 0) {
        PyErr_SetObject(classes.fileError, instance);
      } else {
        PyErr_Clear();
        setError(classes.fileError, e.what());
      }
      Py_XDECREF(instance);
      Py_XDECREF(line);
      Py_XDECREF(file);
      Py_XDECREF(message);
    } catch (const Cancelled& e) {
      setError(classes.cancelled, e.what());
    } catch (const Error& e) {
      setError(classes.error, e.what());
    }
  });

  // The sink never touches Python (skinning::warn holds a lock while it runs,
  // and the thread may not hold the GIL): warnings of a thread inside `call`
  // are collected and issued afterwards; others (a plugin's worker threads)
  // are printed to stderr as the default sink does.
  setWarningSink([](const std::string& message) {
    if (threadWarnings)
      threadWarnings->push_back(message);
    else
      std::cerr << "warning: " << message << '\n';
  });
}

WarningScope::WarningScope() : previous_(threadWarnings) { threadWarnings = &warnings_; }

WarningScope::~WarningScope() { threadWarnings = previous_; }

void WarningScope::emit() {
  threadWarnings = previous_;  // a warning filter's own code must not report into this scope
  std::vector<std::string> pending;
  pending.swap(warnings_);
  for (const auto& message : pending) {
    // Through a str, so invalid UTF-8 is replaced rather than an error.
    PyObject* value = text(message);
    const char* utf8 = value ? PyUnicode_AsUTF8(value) : nullptr;
    const int status = utf8 ? PyErr_WarnEx(classes.warning, utf8, 1) : -1;
    Py_XDECREF(value);
    if (status != 0) throw py::error_already_set();
  }
  threadWarnings = &warnings_;
}

ProgressBridge::ProgressBridge(py::object callable) : callable_(std::move(callable)) {}

ProgressCallback ProgressBridge::callback() {
  return [this](double fraction, std::string_view stage) -> bool {
    // Taking the GIL while the interpreter finalises would end this thread
    // inside the method (see restoreThread); stop the method instead.
    if (interpreterFinalizing()) return false;
    py::gil_scoped_acquire gil;
    if (pending_) return false;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // e.g. KeyboardInterrupt
      if (!callable_.is_none()) {
        py::object answer = callable_(fraction, py::str(stage.data(), stage.size()));
        if (!answer.is_none()) {
          const int truth = PyObject_IsTrue(answer.ptr());
          if (truth < 0) throw py::error_already_set();
          if (truth == 0) return false;
        }
      }
    } catch (...) {
      pending_ = std::current_exception();
      return false;
    }
    return true;
  };
}

void ProgressBridge::rethrowPending() {
  if (pending_) {
    std::exception_ptr p = pending_;
    pending_ = nullptr;
    std::rethrow_exception(p);
  }
}

}  // namespace skinning::python
