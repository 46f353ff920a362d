// The experiment file of `skinning evaluate --config` (plan_file.h): converts
// core's ExperimentFile (read and written in core/src/io/experiment_file.cpp)
// to and from evaluation::Plan.
#include "plan_file.h"

namespace skinning::evaluation {

Plan planOf(const ExperimentFile& e, const std::string& defaultDeformers) {
  Plan plan;
  plan.characters = e.characters;
  plan.methods = e.methods;
  if (plan.methods.empty() && !defaultDeformers.empty())
    plan.methods = methodsForDeformers(e.defaults, parseMethodList(defaultDeformers));
  const ExperimentEvaluation& x = e.evaluation;
  if (x.poses) plan.poseSets = *x.poses;
  if (x.stressBones) plan.stressBones = *x.stressBones;
  if (x.stressSteps) plan.stressSteps = *x.stressSteps;
  if (x.workers) plan.workers = *x.workers;
  if (x.selfIntersections) plan.selfIntersections = *x.selfIntersections;
  return plan;
}

ExperimentFile experimentOf(const Plan& plan) {
  ExperimentFile e;
  // Absolute paths: the file is read relative to its own folder.
  for (const auto& c : plan.characters)
    e.characters.push_back(std::filesystem::absolute(c).lexically_normal().string());
  e.methods = plan.methods;
  e.evaluation = {plan.poseSets, plan.stressBones, plan.stressSteps, plan.workers, plan.selfIntersections};
  return e;
}

Plan parsePlan(const std::string& text, const std::string& name, const std::filesystem::path& folder) {
  return planOf(parseExperimentFile(text, name, folder));
}

Plan readPlanFile(const std::filesystem::path& file) { return planOf(readExperimentFile(file)); }

std::string planToJson(const Plan& plan) { return experimentFileJson(experimentOf(plan)); }

}  // namespace skinning::evaluation
