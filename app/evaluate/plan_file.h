#pragma once
// Evaluation plans written down: the experiment file of `skinning evaluate
// --config F.json` and the method lists of its flags.
//
// The experiment file is a JSON object with the keys of evaluation::Plan (any
// may be left out; the defaults are Plan's):
//   {
//     "characters": ["../shared/data/hand", "model.glb"],  // relative to the file's folder
//     "handles": "cylinder",                                 // or {"name": ..., "parameters": {...}}
//     "solver": {"name": "harmonic", "parameters": {"max-influences": 8}},
//     "deformers": ["lbs", "dqs", {"name": "lbs", "parameters": {"max-influences": 4}}],
//     "poses": ["animation", "stress", "examples"],
//     "stress_bones": [1, 2] or "all", "stress_steps": 7,
//     "workers": 0, "self_intersections": false
//   }
// "parameters" is an object {"key": value} (numbers, strings, booleans) or a
// list of "key=value" strings; the same deformer may appear several times with
// different parameter sets, each its own cell. Unknown keys are errors (a typo
// must not silently fall back to a default).
#include <filesystem>
#include <string>
#include <vector>

#include "evaluation.h"
#include "skinning/method_text.h"

namespace skinning::evaluation {

// Reads an experiment file. Throws Error naming the file, the line and the
// problem (JSON syntax, a key of the wrong type, an unknown key).
Plan readPlanFile(const std::filesystem::path& file);
// Same, from text; `name` is used in messages and `folder` resolves relative
// character paths.
Plan parsePlan(const std::string& text, const std::string& name, const std::filesystem::path& folder);

// The plan as an experiment file (parsePlan reads it back to an equal plan):
// what `skinning evaluate` saves beside its report, so a run given by flags can
// be rerun from a file and edited.
std::string planToJson(const Plan& plan);

// Method lists and labels: skinning/method_text.h (parseMethodList, methodLabel).
using skinning::methodLabel;
using skinning::parseMethodList;

}  // namespace skinning::evaluation
