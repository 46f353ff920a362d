// skinning evaluate: see the usage below.
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "../common.h"
#include "evaluation.h"
#include "plan_file.h"
#include "skinning/error.h"
#include "skinning/io/output_file.h"

namespace fs = std::filesystem;

namespace skinning::cli {
namespace {

std::vector<std::string> commaList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) items.push_back(item);
  return items;
}

// Runs plot_evaluation.py on a report folder (installed in share/skinning, or
// in the source tree) with python3; returns the PNG files it wrote, or nothing
// when python3, matplotlib or the script is missing or fails.
std::vector<std::string> plotEvaluation(const fs::path& folder) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  fs::path script;
  for (const fs::path& candidate :
       {exe.parent_path() / ".." / "share" / "skinning" / "plot_evaluation.py",
        fs::path(SKINNING_SOURCE_DIR) / "docs" / "examples" / "python" / "plot_evaluation.py"})
    if (fs::exists(candidate, ec)) {
      script = candidate;
      break;
    }
  if (script.empty()) return {};
  const fs::path list = folder / ".plots.txt";
  // The python3 on PATH first, then the system's (a pyenv shim on PATH may lack matplotlib).
  for (const char* python : {"python3", "/usr/bin/python3"}) {
    const std::string command = std::string(python) + " '" + script.string() + "' '" + folder.string() + "' > '" +
                                list.string() + "' 2>/dev/null";
    const int status = std::system(command.c_str());
    std::vector<std::string> files;
    {
      std::ifstream in(list);
      for (std::string line; std::getline(in, line);)
        if (!line.empty()) files.push_back(line);
    }
    fs::remove(list, ec);
    if (status == 0) return files;
  }
  return {};
}

// skinning evaluate: the grid of evaluation.h, written as results.csv,
// results.json and report.md into --out-dir (each file atomically).
int cmdEvaluate(const Arguments& args, PluginManager& plugins) {
  const fs::path out = args.required("out-dir");
  std::error_code made;
  fs::create_directories(out, made);  // an existing folder is fine; the check below names any problem
  io::checkWritableDirectory(out);
  // An experiment file first; flags given beside it override its values.
  // The methods: --handles / --solver replace those of every method of the
  // file, --deformer replaces its methods by one per deformer.
  ExperimentFile experiment;
  if (auto config = args.value("config")) experiment = readExperimentFile(*config);
  if (!args.positional().empty()) experiment.characters = args.positional();
  auto overrideStep = [&](const char* name, const char* parameters, MethodChoice MethodSet::*step) {
    if (!args.has(name) && !args.has(parameters)) return;
    const MethodChoice choice{args.value(name, (experiment.defaults.*step).name), args.all(parameters)};
    experiment.defaults.*step = choice;
    for (MethodSet& m : experiment.methods) m.*step = choice;
  };
  overrideStep("handles", "handles-param", &MethodSet::handles);
  overrideStep("solver", "solver-param", &MethodSet::solver);
  if (auto deformers = args.value("deformer"))
    experiment.methods =
        methodsForDeformers(experiment.methods.empty() ? experiment.defaults : experiment.methods.front(),
                            evaluation::parseMethodList(*deformers));
  evaluation::Plan plan = evaluation::planOf(experiment, evaluation::kDefaultDeformers);
  if (args.has("poses")) plan.poseSets = commaList(*args.value("poses"));
  if (auto bones = args.value("stress-bones")) {
    plan.stressBones.clear();
    if (*bones != "all")
      for (const auto& b : commaList(*bones)) {
        try {
          plan.stressBones.push_back(std::stoi(b));
        } catch (...) {
          throw Error("--stress-bones '" + *bones + "': expected all or bone numbers separated by commas");
        }
      }
  }
  plan.stressSteps = static_cast<int>(args.integer("stress-steps", plan.stressSteps, 2, 181));
  plan.workers = static_cast<int>(args.integer("workers", plan.workers, 0, 1024));
  // Finished cells are kept here until the report is written: a killed run resumes.
  plan.cacheDir = out / ".cells";
  if (args.has("no-self-intersections")) plan.selfIntersections = false;
  if (args.has("fresh")) fs::remove_all(plan.cacheDir);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<evaluation::Row> rows = evaluation::run(
      plugins.registry(), plan, [](const std::string& m) { std::cout << "evaluate: " << m << std::endl; });
  const double seconds = millisecondsSince(start) / 1000.0;
  const std::string& command = args.commandLine();
  std::ostringstream report;
  report << "# Evaluation\n\nMade by `" << command << "` (skinning " << SKINNING_VERSION << ", " << rows.size()
         << " evaluated poses in " << formatNumber(seconds)
         << " s). Rerun the command to reproduce it (or `skinning "
            "evaluate --config experiment.json --out-dir DIR`: the same grid as a file, saved beside this report); "
            "every pose is a "
         << "row of `results.csv` (timings in `timings.csv`, both in `results.json`).\n\n"
         << evaluation::summaryTable(rows)
         << "\nMetrics: RMS and max distance to the ground truth (example shapes) in % of the rest bounding-box "
            "diagonal; volume ratio to rest (divergence theorem, closed meshes only, else empty); |one-ring area ratio "
            "- 1| (95th percentile and max over vertices); edge-length distortion |l/l0 - 1| per vertex; twist "
            "collapse (stress poses): the smallest cross-section at the stressed joint relative to rest (1: none, 0: "
            "collapsed to the axis); deform time of one frame, bind time of the cell.\n";
  io::writeFileAtomically(out / "experiment.json", evaluation::planToJson(plan));
  io::writeFileAtomically(out / "results.csv", evaluation::toCsv(rows));
  io::writeFileAtomically(out / "timings.csv", evaluation::timingsCsv(rows));
  io::writeFileAtomically(out / "results.json", evaluation::toJson(rows));
  io::writeFileAtomically(out / "report.md", report.str());
  std::error_code ignored;
  fs::remove_all(plan.cacheDir, ignored);
  if (!args.has("no-plots")) {
    // The plots come from matplotlib (plot_evaluation.py); without it the report says how to get them.
    const std::vector<std::string> plots = plotEvaluation(out);
    report << "\n## Plots\n\n";
    if (plots.empty())
      report << "No plots: they need python3 with matplotlib (`apt install python3-matplotlib`) and "
                "plot_evaluation.py (share/skinning/, or docs/examples/python/ in the source tree).\n";
    for (const auto& png : plots) report << "![" << png << "](" << png << ")\n";
    io::writeFileAtomically(out / "report.md", report.str());
  }
  std::cout << "wrote " << rows.size() << " rows to " << (out / "results.csv").string()
            << ", results.json and report.md in " << formatNumber(seconds) << " s\n";
  return 0;
}

}  // namespace

Command evaluateCommand() {
  return {"evaluate",
          "skinning evaluate [--config EXPERIMENT.json] DIR|MODEL... [--handles NAME] [--solver NAME]\n"
          "                  [--deformer \"lbs,dqs,lbs(max-influences=4),...\"]\n"
          "                  [--poses animation,stress,examples,loo,reference] [--stress-bones all|K,K] "
          "[--stress-steps N]\n"
          "                  [--workers N (default: every core)] [--fresh] --out-dir DIR\n"
          "  --config: the grid as an experiment file (docs/experiments.md; one the viewer saved works too: its views\n"
          "  are the methods); flags beside it override its values (--handles, --solver: of every method;\n"
          "  --deformer: the methods become one per deformer);\n"
          "  a deformer may appear several times with different parameters in parentheses, each its own cell;\n"
          "  a killed run resumes: finished cells are kept in DIR/.cells until the report is written (--fresh: ignore "
          "them)\n"
          "  plots (PNG, embedded in report.md) with python3-matplotlib unless --no-plots;\n"
          "  self-intersecting triangles are counted per pose (CGAL, ~13 ms a pose on 10k triangles), so a volume\n"
          "  measured through a surface that passes through itself is flagged; --no-self-intersections skips it\n"
          "  a grid of deformers over characters and pose sets, measured (distance to truth, volume, area and edge\n"
          "  distortion, twist collapse); writes results.csv (independent of --workers), timings.csv, results.json, "
          "report.md",
          "measure and compare deformers over characters and poses",
          {"config", "handles", "handles-param", "solver", "solver-param", "deformer", "poses", "stress-bones",
           "stress-steps", "workers", "out-dir"},
          {"fresh", "no-plots", "no-self-intersections"},
          cmdEvaluate};
}

}  // namespace skinning::cli
