#pragma once
// Evaluation plans written down: the experiment file (skinning/experiment_file.h,
// docs/experiments.md) as an evaluation::Plan, and back. `skinning evaluate
// --config F.json` reads it, and saves the plan it ran beside its report.
//
// The evaluation uses the file's characters (all of them), its methods (cells =
// characters x methods; the shorthand "handles" + "solver" + "deformers" gives
// one method per deformer) and its evaluation keys (poses, stress_bones,
// stress_steps, workers, self_intersections); the viewer's keys are read
// (checked) and not used.
#include <filesystem>
#include <string>
#include <vector>

#include "evaluation.h"
#include "skinning/experiment_file.h"
#include "skinning/method_text.h"

namespace skinning::evaluation {

// The deformers of the command line's and the file's default grid, with the
// file's handles and solver, when it names no methods.
inline constexpr const char* kDefaultDeformers = "lbs,dqs";

// The plan of an experiment file: its keys over Plan's defaults. With no
// methods in the file, `defaultDeformers` with the file's top-level handles and
// solver (empty: none, checkPlan then refuses the plan).
Plan planOf(const ExperimentFile& experiment, const std::string& defaultDeformers = "");
// The experiment file of a plan (every evaluation key written).
ExperimentFile experimentOf(const Plan& plan);

// Reads an experiment file as a plan. Throws Error naming the file, the line and the
// problem (JSON syntax, a key of the wrong type, an unknown key).
Plan readPlanFile(const std::filesystem::path& file);
// Same, from text; `name` is used in messages and `folder` resolves relative
// paths.
Plan parsePlan(const std::string& text, const std::string& name, const std::filesystem::path& folder);

// The plan as an experiment file (parsePlan reads it back to an equal plan;
// the viewer opens it: the first character, the methods as views): what
// `skinning evaluate` saves beside its report, so a run given by flags can be
// rerun from a file, edited, or looked at.
std::string planToJson(const Plan& plan);

// Method lists and labels: skinning/method_text.h (parseMethodList, methodLabel).
using skinning::methodLabel;
using skinning::parseMethodList;

}  // namespace skinning::evaluation
