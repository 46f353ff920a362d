// Experiment files and method lists (plan_file.h): what they read, what they
// reject (with the file and line), and that a saved plan reads back equal.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plan_file.h"
#include "scratch_folder.h"
#include "skinning/error.h"
#include "skinning/experiment_file.h"

using namespace skinning;
using evaluation::parseMethodList;
using evaluation::parsePlan;
using skinning::methodLabel;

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
  // The shorthand: one method per deformer, each with the handles and the solver.
  ASSERT_EQ(plan.methods.size(), 3u);
  for (const MethodSet& m : plan.methods) {
    EXPECT_EQ(m.handles.name, "cylinder");
    EXPECT_EQ(m.handles.parameters, (std::vector<std::string>{"fill-empty=false", "radius=0.5"}));
    EXPECT_EQ(m.solver.name, "harmonic");
    EXPECT_TRUE(m.solver.parameters.empty());
  }
  EXPECT_EQ(plan.methods[0].deformer.name, "lbs");
  EXPECT_TRUE(plan.methods[0].deformer.parameters.empty());
  EXPECT_EQ(plan.methods[1].deformer.parameters, std::vector<std::string>{"max-influences=4"});
  EXPECT_EQ(plan.methods[2].deformer.name, "perface");
  EXPECT_EQ(plan.methods[2].deformer.parameters, std::vector<std::string>{"weighting=area"});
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
  EXPECT_TRUE(defaults.methods.empty()) << "no methods: the command line's default deformers apply";
  // With default deformers (skinning evaluate's lbs,dqs), the file's handles and solver.
  const auto withDefaults = evaluation::planOf(
      parseExperimentFile(R"({"characters": ["hand"], "solver": "bbw"})", "grid.json", "/base"), "lbs,dqs");
  ASSERT_EQ(withDefaults.methods.size(), 2u);
  EXPECT_EQ(withDefaults.methods[1].deformer.name, "dqs");
  EXPECT_EQ(withDefaults.methods[1].solver.name, "bbw");
  EXPECT_EQ(withDefaults.methods[1].handles.name, "");
}

// The version-2 "methods" list: every method its own handles, solver and
// deformer; an entry without one takes the first entry's, the first the top level's.
TEST(PlanFile, MethodsWithTheirOwnHandlesAndSolvers) {
  const auto plan = parsePlan(R"json({
    "version": 2,
    "character": "hand",
    "handles": "cylinder",
    "methods": [
      {"solver": {"name": "bbw", "parameters": ["order=2"]}, "deformer": "lbs"},
      {"deformer": "dqs"},
      {"handles": "file", "solver": "harmonic", "deformer": "lbs(max-influences=2)"}
    ]
  })json",
                              "grid.json", "/base");
  EXPECT_EQ(plan.characters, std::vector<std::string>{"/base/hand"}) << "\"character\" is one character";
  ASSERT_EQ(plan.methods.size(), 3u);
  EXPECT_EQ(plan.methods[0].handles.name, "cylinder");
  EXPECT_EQ(plan.methods[0].solver.name, "bbw");
  EXPECT_EQ(plan.methods[0].solver.parameters, std::vector<std::string>{"order=2"});
  EXPECT_EQ(plan.methods[1].handles.name, "cylinder");
  EXPECT_EQ(plan.methods[1].solver.parameters, std::vector<std::string>{"order=2"}) << "the first entry's";
  EXPECT_EQ(plan.methods[1].deformer.name, "dqs");
  EXPECT_EQ(plan.methods[2].handles.name, "file");
  EXPECT_EQ(plan.methods[2].solver.name, "harmonic");
  EXPECT_EQ(plan.methods[2].deformer.parameters, std::vector<std::string>{"max-influences=2"});
  // Saved and read back: the same methods.
  const auto back = parsePlan(evaluation::planToJson(plan), "saved.json", "/elsewhere");
  ASSERT_EQ(back.methods.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(methodLabel(back.methods[i].handles), methodLabel(plan.methods[i].handles)) << i;
    EXPECT_EQ(methodLabel(back.methods[i].solver), methodLabel(plan.methods[i].solver)) << i;
    EXPECT_EQ(methodLabel(back.methods[i].deformer), methodLabel(plan.methods[i].deformer)) << i;
  }
  // Cell labels say the handles and solver when the methods differ in them.
  const auto labels = evaluation::methodLabels(plan.methods);
  EXPECT_EQ(labels[0], "lbs with cylinder handles, bbw(order=2) weights");
  EXPECT_EQ(labels[2], "lbs(max-influences=2) with file handles, harmonic weights");
  EXPECT_EQ(evaluation::methodLabels(methodsForDeformers({{"cylinder", {}}, {}, {}}, parseMethodList("lbs,dqs"))),
            (std::vector<std::string>{"lbs", "dqs"}));
}

// A file the viewer saved (version 1, its views and display keys) is a plan:
// its views are the methods, its viewer keys are read and not used.
TEST(PlanFile, ViewerVersionOneFileIsAPlan) {
  const auto plan = parsePlan(R"json({
    "version": 1,
    "character": "../shared/data/cylinder",
    "views": [
      {"handles": {"name": "cylinder"}, "solver": {"name": "harmonic"},
       "deformer": {"name": "deltamush", "parameters": ["max-influences=1"]}},
      {"deformer": {"name": "ddm", "parameters": ["max-influences=1"]}}
    ],
    "color": {"mode": "difference", "bone": 1, "reference": "view 1"},
    "pose": {"source": "rest", "bones": [{"bone": 1, "bend": 90}]},
    "camera": {"yaw": 90, "pitch": 0},
    "display": {"skeleton": true, "skeleton_style": "thin"}
  })json",
                              "figure.json", "/docs/figures/experiments");
  EXPECT_EQ(plan.characters, std::vector<std::string>{"/docs/figures/shared/data/cylinder"});
  ASSERT_EQ(plan.methods.size(), 2u);
  EXPECT_EQ(plan.methods[0].deformer.name, "deltamush");
  EXPECT_EQ(plan.methods[1].deformer.name, "ddm");
  EXPECT_EQ(plan.methods[1].deformer.parameters, std::vector<std::string>{"max-influences=1"});
  EXPECT_EQ(plan.methods[1].handles.name, "cylinder") << "from the first view";
  EXPECT_EQ(plan.methods[1].solver.name, "harmonic");
  EXPECT_EQ(plan.poseSets, evaluation::Plan{}.poseSets) << "the evaluation's keys keep their defaults";
}

// Unknown keys are refused at every level, with the line they are on.
TEST(PlanFile, UnknownKeysAtEveryLevelNameTheirLine) {
  const std::string file = R"json({
  "version": 2,
  "characters": ["hand"],
  "methods": [
    {"deformer": "lbs"},
    {"deformer": "dqs",
     "solver": "bbw"}
  ],
  "color": {"mode": "weights",
            "fixed_range": true},
  "pose": {"bones": [{"bone": 1},
                     {"bone": 2, "twist": 30}]},
  "camera": {"yaw": 3},
  "display": {}
})json";
  EXPECT_EQ(messageOf(file), "(no error)");
  struct Typo {
    std::string key, misspelt, expected;
  };
  for (const Typo& t : std::vector<Typo>{
           {"\"solver\"", "\"solvr\"", "grid.json:7: \"methods[1].solvr\": unknown key (handles, solver, deformer)"},
           {"\"fixed_range\"", "\"fixed_rang\"",
            "grid.json:10: \"color.fixed_rang\": unknown key (mode, bone, reference, fixed_range, lo, hi, references, "
            "checker_scale)"},
           {"\"twist\"", "\"twits\"", "grid.json:12: \"pose.bones[1].twits\": unknown key (bone, twist, bend, side)"},
           {"\"display\"", "\"displai\"", "grid.json:14: \"displai\": unknown key (version, characters,"}}) {
    std::string text = file;
    text.replace(text.find(t.key), t.key.size(), t.misspelt);
    EXPECT_NE(messageOf(text).find(t.expected), std::string::npos) << messageOf(text);
  }
  EXPECT_NE(messageOf("{\n  \"methods\": [{\"deformer\": {\"name\": \"lbs\",\n   \"params\": []}}]}")
                .find("grid.json:3: \"methods[0].deformer.params\": unknown key (name, parameters)"),
            std::string::npos)
      << messageOf("{\n  \"methods\": [{\"deformer\": {\"name\": \"lbs\",\n   \"params\": []}}]}");
  EXPECT_NE(messageOf(R"({"deformers": ["lbs"], "methods": [{}]})").find("not both"), std::string::npos);
  EXPECT_NE(messageOf(R"({"version": 3})").find("\"version\": 3 is outside 1..2"), std::string::npos);
}

TEST(PlanFile, SavedPlanReadsBackEqual) {
  evaluation::Plan plan;
  plan.characters = {"/data/hand", "/data/context-aware"};
  plan.methods = methodsForDeformers({{"cylinder", {"fill-empty=false"}}, {}, {}},
                                     {{"lbs", {}}, {"lbs", {"max-influences=2"}}, {"dqs", {}}});
  plan.poseSets = {"stress"};
  plan.stressBones = {2};
  plan.stressSteps = 9;
  plan.selfIntersections = true;
  const auto back = parsePlan(evaluation::planToJson(plan), "saved.json", "/elsewhere");
  EXPECT_EQ(back.characters, plan.characters);
  ASSERT_EQ(back.methods.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back.methods[i].handles.name, "cylinder");
    EXPECT_EQ(back.methods[i].handles.parameters, std::vector<std::string>{"fill-empty=false"});
    EXPECT_EQ(back.methods[i].solver.name, "");
    EXPECT_EQ(back.methods[i].deformer.name, plan.methods[i].deformer.name);
    EXPECT_EQ(back.methods[i].deformer.parameters, plan.methods[i].deformer.parameters);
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
      messageOf("{\n\n  \"stress_steps\": \"seven\"\n}").find("grid.json:3: \"stress_steps\": must be an integer"),
      std::string::npos);
  EXPECT_NE(messageOf("{\"stress_steps\": 1}").find("outside 2..181"), std::string::npos);
  EXPECT_NE(
      messageOf("{\"deformers\": [{\"nam\": \"lbs\"}]}").find("\"deformers[0].nam\": unknown key (name, parameters)"),
      std::string::npos);
  EXPECT_NE(
      messageOf("{\"deformers\": [{\"name\": \"lbs\", \"params\": {}}]}").find("\"deformers[0].params\": unknown key"),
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
  EXPECT_EQ(plan.methods.size(), 2u);
  EXPECT_THROW(evaluation::readPlanFile(folder / "missing.json"), Error);
}
