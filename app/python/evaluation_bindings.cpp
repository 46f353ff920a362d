// skinning.evaluation_cells / evaluate_cell / evaluation_csv_header: the
// evaluation harness (app/evaluate/evaluation.h) one cell at a time, so a
// cluster can run one task per cell (docs/examples/python/evaluate_on_dask.py)
// and gather the same results.csv as `skinning evaluate`.
#include "evaluation_bindings.h"

#include <pybind11/stl.h>

#include "evaluation.h"
#include "host.h"

namespace skinning::python {

namespace {

std::vector<std::string> strings(const py::dict& d, const char* key, std::vector<std::string> fallback) {
  if (!d.contains(key)) return fallback;
  return d[key].cast<std::vector<std::string>>();
}

MethodChoice method(const py::handle& value) {
  if (py::isinstance<py::str>(value)) return {value.cast<std::string>(), {}};
  const py::dict d = value.cast<py::dict>();
  return {d["name"].cast<std::string>(),
          d.contains("parameters") ? d["parameters"].cast<std::vector<std::string>>() : std::vector<std::string>{}};
}

// The plan from a dict: {"characters": [...], "deformers": ["lbs", {"name": "lbs", "parameters": ["k=v"]}],
// "handles": name or {...}, "solver": name or {...}, "poses": [...], "stress_bones": [...], "stress_steps": n}.
evaluation::Plan planOf(const py::dict& d) {
  evaluation::Plan plan;
  plan.characters = strings(d, "characters", {});
  if (d.contains("deformers"))
    for (const auto& item : d["deformers"].cast<py::list>()) plan.deformers.push_back(method(item));
  if (d.contains("handles")) plan.handles = method(d["handles"]);
  if (d.contains("solver")) plan.solver = method(d["solver"]);
  plan.poseSets = strings(d, "poses", plan.poseSets);
  if (d.contains("stress_bones")) plan.stressBones = d["stress_bones"].cast<std::vector<int>>();
  if (d.contains("stress_steps")) plan.stressSteps = d["stress_steps"].cast<int>();
  return plan;
}

}  // namespace

void bindEvaluation(py::module_& m) {
  m.def(
      "evaluation_cells",
      [](const py::dict& d) {
        const evaluation::Plan plan = planOf(d);
        const auto manager = pluginManager();
        const auto ids = call(true, [&] { return evaluation::cells(manager->registry(), plan); });
        py::list out;
        for (const auto& id : ids) out.append(py::make_tuple(id.character, id.deformer, id.description));
        return out;
      },
      py::arg("plan"),
      "The cells of an evaluation plan, in grid order: a list of (character index, deformer index, description). "
      "plan: {characters, deformers, handles, solver, poses, stress_bones, stress_steps} as for `skinning evaluate`.");
  m.def(
      "evaluate_cell",
      [](const py::dict& d, int character, int deformer) {
        const evaluation::Plan plan = planOf(d);
        const auto manager = pluginManager();
        return call(true, [&] {
          const auto rows = evaluation::runCell(manager->registry(), plan, {character, deformer, ""});
          std::string csv = evaluation::toCsv(rows);
          return csv.substr(csv.find('\n') + 1);  // the rows without the header
        });
      },
      py::arg("plan"), py::arg("character"), py::arg("deformer"),
      "Evaluates one cell (prepares its character: handles and weights) and returns its rows as CSV lines without "
      "the header; evaluation_csv_header() + the cells' lines in the order of evaluation_cells() is "
      "`skinning evaluate`'s results.csv, byte for byte.");
  m.def(
      "evaluation_csv_header",
      [] {
        const std::string csv = evaluation::toCsv({});
        return csv;
      },
      "The header line of results.csv.");
}

}  // namespace skinning::python
