// skinning.evaluation_cells / evaluate_cell / evaluation_csv_header: the
// evaluation harness (app/evaluate/evaluation.h) one cell at a time, so a
// cluster can run one task per cell (docs/examples/python/evaluate_on_dask.py)
// and gather the same results.csv as `skinning evaluate`.
#include "evaluation_bindings.h"

#include <pybind11/stl.h>

#include <filesystem>

#include "evaluation.h"
#include "host.h"
#include "plan_file.h"

namespace skinning::python {

namespace {

// The plan from a dict with the keys of an experiment file (plan_file.h), or
// from the path of such a file. The dict goes through JSON so that both are
// read by the same code.
evaluation::Plan planOf(const py::object& plan) {
  if (py::isinstance<py::str>(plan)) return evaluation::readPlanFile(plan.cast<std::string>());
  const std::string text = py::module_::import("json").attr("dumps")(plan).cast<std::string>();
  return evaluation::parsePlan(text, "plan", std::filesystem::current_path());
}

}  // namespace

void bindEvaluation(py::module_& m) {
  m.def(
      "evaluation_cells",
      [](const py::object& d) {
        const auto manager = pluginManager();
        const evaluation::Plan plan = call(false, [&] { return planOf(d); });  // Python's json: with the GIL
        const auto ids = call(true, [&] { return evaluation::cells(manager->registry(), plan); });
        py::list out;
        for (const auto& id : ids) out.append(py::make_tuple(id.character, id.method, id.description));
        return out;
      },
      py::arg("plan"),
      "The cells of an evaluation plan, in grid order: a list of (character index, method index, description). "
      "plan: a dict with the keys of an experiment file ({characters, methods or handles + solver + deformers, "
      "poses, stress_bones, stress_steps, ...}, docs/experiments.md), or the path of one (`skinning evaluate "
      "--config`); the methods are its \"methods\" list, or one per deformer of the shorthand.");
  m.def(
      "evaluate_cell",
      [](const py::object& d, int character, int method) {
        const auto manager = pluginManager();
        const evaluation::Plan plan = call(false, [&] { return planOf(d); });
        return call(true, [&] {
          const auto rows = evaluation::runCell(manager->registry(), plan, {character, method, ""});
          std::string csv = evaluation::toCsv(rows);
          return csv.substr(csv.find('\n') + 1);  // the rows without the header
        });
      },
      py::arg("plan"), py::arg("character"), py::arg("method"),
      "Evaluates one cell (prepares its character: handles and weights) and returns its rows as CSV lines without "
      "the header; evaluation_csv_header() + the cells' lines in the order of evaluation_cells() is "
      "`skinning evaluate`'s results.csv, byte for byte.");
  m.def(
      "read_experiment",
      [](const std::string& path) {
        const std::string text = call(false, [&] { return evaluation::planToJson(evaluation::readPlanFile(path)); });
        return py::module_::import("json").attr("loads")(text);
      },
      py::arg("path"),
      "An experiment file (`skinning evaluate --config`, docs/experiments.md) as a plan dict, its character paths made "
      "absolute, "
      "defaults filled in: what to hand to cluster workers that may not see the file.");
  m.def(
      "evaluation_csv_header",
      [] {
        const std::string csv = evaluation::toCsv({});
        return csv;
      },
      "The header line of results.csv.");
}

}  // namespace skinning::python
