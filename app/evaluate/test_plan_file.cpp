// Experiment files and method lists (plan_file.h): what they read, what they
// reject (with the file and line), and that a saved plan reads back equal.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plan_file.h"
#include "scratch_folder.h"
#include "skinning/error.h"

using namespace skinning;
using evaluation::parseMethodList;
using evaluation::parsePlan;

namespace {

std::string messageOf(const std::string& text) {
  try {
    parsePlan(text, "grid.json", "/base");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(MethodList, NamesWithParameterSets) {
  const auto m = parseMethodList("lbs, dqs,lbs(max-influences=2),perface(weighting=area, k=3)");
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].name, "lbs");
  EXPECT_TRUE(m[0].parameters.empty());
  EXPECT_EQ(m[1].name, "dqs");
  EXPECT_EQ(m[2].name, "lbs");
  EXPECT_EQ(m[2].parameters, std::vector<std::string>{"max-influences=2"});
  EXPECT_EQ(m[3].parameters, (std::vector<std::string>{"weighting=area", "k=3"}));
  // Labels read back to the same methods.
  for (const auto& method : m) {
    const auto again = parseMethodList(evaluation::methodLabel(method));
    ASSERT_EQ(again.size(), 1u);
    EXPECT_EQ(again[0].name, method.name);
    EXPECT_EQ(again[0].parameters, method.parameters);
  }
  EXPECT_EQ(evaluation::methodLabel(m[3]), "perface(weighting=area,k=3)");
  EXPECT_TRUE(parseMethodList("").empty());
  EXPECT_EQ(parseMethodList("lbs,,dqs,").size(), 2u);
  EXPECT_THROW(parseMethodList("lbs(max-influences=2"), Error);
  EXPECT_THROW(parseMethodList("lbs(max-influences)"), Error);
  EXPECT_THROW(parseMethodList("(k=1)"), Error);
  EXPECT_THROW(parseMethodList("lbs)x"), Error);
  EXPECT_THROW(parseMethodList("lbs(k=1)dqs"), Error);
}

TEST(PlanFile, EveryKeyIsRead) {
  const auto plan = parsePlan(R"json({
    // comments are allowed
    "characters": ["hand", "/data/model.glb"],
    "handles": {"name": "cylinder", "parameters": {"radius": 0.5, "fill-empty": false}},
    "solver": "harmonic",
    "deformers": ["lbs", {"name": "lbs", "parameters": ["max-influences=4"]}, "perface(weighting=area)"],
    "poses": ["stress", "loo"],
    "stress_bones": [1, 3],
    "stress_steps": 5,
    "workers": 2,
    "self_intersections": true
  })json",
                              "grid.json", "/base/dir");
  EXPECT_EQ(plan.characters, (std::vector<std::string>{"/base/dir/hand", "/data/model.glb"}))
      << "relative to the file's folder";
  EXPECT_EQ(plan.handles.name, "cylinder");
  EXPECT_EQ(plan.handles.parameters, (std::vector<std::string>{"fill-empty=false", "radius=0.5"}));
  EXPECT_EQ(plan.solver.name, "harmonic");
  ASSERT_EQ(plan.deformers.size(), 3u);
  EXPECT_EQ(plan.deformers[1].parameters, std::vector<std::string>{"max-influences=4"});
  EXPECT_EQ(plan.deformers[2].name, "perface");
  EXPECT_EQ(plan.poseSets, (std::vector<std::string>{"stress", "loo"}));
  EXPECT_EQ(plan.stressBones, (std::vector<int>{1, 3}));
  EXPECT_EQ(plan.stressSteps, 5);
  EXPECT_EQ(plan.workers, 2);
  EXPECT_TRUE(plan.selfIntersections);

  // Left-out keys keep Plan's defaults.
  const auto defaults = parsePlan(R"({"characters": ["hand"]})", "grid.json", "/base");
  const evaluation::Plan fresh;
  EXPECT_EQ(defaults.poseSets, fresh.poseSets);
  EXPECT_EQ(defaults.stressSteps, fresh.stressSteps);
  EXPECT_EQ(defaults.solver.name, fresh.solver.name);
}

TEST(PlanFile, SavedPlanReadsBackEqual) {
  evaluation::Plan plan;
  plan.characters = {"/data/hand", "/data/context-aware"};
  plan.handles = {"cylinder", {"fill-empty=false"}};
  plan.deformers = {{"lbs", {}}, {"lbs", {"max-influences=2"}}, {"dqs", {}}};
  plan.poseSets = {"stress"};
  plan.stressBones = {2};
  plan.stressSteps = 9;
  plan.selfIntersections = true;
  const auto back = parsePlan(evaluation::planToJson(plan), "saved.json", "/elsewhere");
  EXPECT_EQ(back.characters, plan.characters);
  EXPECT_EQ(back.handles.name, plan.handles.name);
  EXPECT_EQ(back.handles.parameters, plan.handles.parameters);
  ASSERT_EQ(back.deformers.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.deformers[i].name, plan.deformers[i].name);
    EXPECT_EQ(back.deformers[i].parameters, plan.deformers[i].parameters);
  }
  EXPECT_EQ(back.poseSets, plan.poseSets);
  EXPECT_EQ(back.stressBones, plan.stressBones);
  EXPECT_EQ(back.stressSteps, 9);
  EXPECT_TRUE(back.selfIntersections);
}

TEST(PlanFile, ErrorsNameTheFileTheLineAndTheProblem) {
  EXPECT_NE(messageOf("{\n  \"characters\": [\"hand\"],\n  \"deformers\": [\"lbs\",]\n}")
                .find("grid.json:3: JSON syntax error"),
            std::string::npos)
      << messageOf("{\n  \"characters\": [\"hand\"],\n  \"deformers\": [\"lbs\",]\n}");
  EXPECT_NE(messageOf("{\n  \"characters\": [\"hand\"],\n  \"stres_steps\": 3\n}")
                .find("grid.json:3: \"stres_steps\": unknown key"),
            std::string::npos);
  EXPECT_NE(
      messageOf("{\n\n  \"stress_steps\": \"seven\"\n}").find("grid.json:3: \"stress_steps\": expected an integer"),
      std::string::npos);
  EXPECT_NE(messageOf("{\"stress_steps\": 1}").find("outside 2..181"), std::string::npos);
  EXPECT_NE(messageOf("{\"deformers\": [{\"nam\": \"lbs\"}]}").find("a method is a name or an object"),
            std::string::npos);
  EXPECT_NE(messageOf("{\"deformers\": [{\"name\": \"lbs\", \"params\": {}}]}").find("unknown key \"params\""),
            std::string::npos);
  EXPECT_NE(messageOf("{\"solver\": {\"name\": \"harmonic\", \"parameters\": {\"x\": [1]}}}").find("a parameter value"),
            std::string::npos);
  EXPECT_NE(messageOf("[1, 2]").find("grid.json:1: an experiment file is a JSON object"), std::string::npos);
  EXPECT_NE(messageOf("").find("grid.json:1: JSON syntax error"), std::string::npos);
}

TEST(PlanFile, ReadsFilesWithByteOrderMarkAndCrLf) {
  const test::ScratchFolder scratch("plan_file");
  const auto& folder = scratch.path();
  const auto file = folder / "grid.json";
  std::ofstream(file, std::ios::binary)
      << "\xEF\xBB\xBF{\r\n  \"characters\": [\"hand\"],\r\n  \"deformers\": \"lbs,dqs\"\r\n}\r\n";
  const auto plan = evaluation::readPlanFile(file);
  EXPECT_EQ(plan.characters, std::vector<std::string>{(folder / "hand").string()});
  EXPECT_EQ(plan.deformers.size(), 2u);
  EXPECT_THROW(evaluation::readPlanFile(folder / "missing.json"), Error);
}
