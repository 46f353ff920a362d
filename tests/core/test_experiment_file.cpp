// The experiment file (skinning/experiment_file.h): every key written and read
// back, relative paths, the shorthand and the inheritance of methods, and
// unknown keys refused at every level with the line they are on.
#include <gtest/gtest.h>

#include "skinning/error.h"
#include "skinning/experiment_file.h"
#include "skinning/method_text.h"

using namespace skinning;

namespace {

std::string messageOf(const std::string& text) {
  try {
    parseExperimentFile(text, "e.json", "/base");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// An experiment with every key set to a value other than its default.
ExperimentFile everyKey() {
  ExperimentFile e;
  e.characters = {"/data/hand", "/data/model.glb"};
  e.animation = "together";
  e.defaults = {{"cylinder", {"radius=0.5"}}, {"bbw", {}}, {}};
  e.methods = {{{"cylinder", {"radius=0.5"}}, {"bbw", {}}, {"lbs", {}}},
               {{"cylinder", {"radius=0.5"}}, {"harmonic", {"max-influences=4"}}, {"dqs", {}}},
               {{}, {"file", {}}, {"lbs", {"max-influences=2"}}}};
  e.evaluation = {std::vector<std::string>{"stress", "loo"}, std::vector<int>{1, 3}, 5, 2, false};
  e.color = {"difference", 3, "truth", true, -0.5, 0.25, std::vector<std::string>{"", "view 1", "example 2"}, 24};
  e.overlay = true;
  e.pose = {"example", 2, 0.75, 3.5, "/data/pose.dmat", std::vector<ExperimentBoneRotation>{{1, {30, -20, 5}}}};
  e.truth = "/data/truth.obj";
  e.truthSequence = "/data/frames";
  e.obj = "/data/shown.obj";
  e.camera = {Eigen::Vector3d(1, -2, 0.5), 4.5, 30, -15, 2, true};
  e.display = {
      false, true, true, false, false, "thin", "off", std::vector<std::string>{"default", "none", "translucent"}, "on"};
  e.slice = {true, 0.25, Eigen::Vector2d(20, -10)};
  return e;
}

}  // namespace

TEST(ExperimentFile, EveryKeyReadsBackEqual) {
  const ExperimentFile e = everyKey();
  const std::string text = experimentFileJson(e);
  const ExperimentFile back = parseExperimentFile(text, "e.json", "/elsewhere");
  EXPECT_NE(text.find("\"version\": 2"), std::string::npos);
  EXPECT_EQ(back.version, 2);
  EXPECT_EQ(back.characters, e.characters);
  EXPECT_EQ(back.animation, e.animation);
  EXPECT_EQ(methodLabel(back.defaults.handles), "cylinder(radius=0.5)");
  EXPECT_EQ(methodLabel(back.defaults.solver), "bbw");
  ASSERT_EQ(back.methods.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(methodLabel(back.methods[i].handles), methodLabel(e.methods[i].handles));
    EXPECT_EQ(methodLabel(back.methods[i].solver), methodLabel(e.methods[i].solver));
    EXPECT_EQ(methodLabel(back.methods[i].deformer), methodLabel(e.methods[i].deformer));
  }
  EXPECT_EQ(back.methods[2].handles.name, "") << "an empty handles name differs from the first method's";
  EXPECT_EQ(back.evaluation.poses, e.evaluation.poses);
  EXPECT_EQ(back.evaluation.stressBones, e.evaluation.stressBones);
  EXPECT_EQ(back.evaluation.stressSteps, 5);
  EXPECT_EQ(back.evaluation.workers, 2);
  EXPECT_EQ(back.evaluation.selfIntersections, false);
  EXPECT_EQ(back.color.mode, "difference");
  EXPECT_EQ(back.color.bone, 3);
  EXPECT_EQ(back.color.reference, "truth");
  EXPECT_EQ(back.color.fixedRange, true);
  EXPECT_EQ(back.color.lo, -0.5);
  EXPECT_EQ(back.color.hi, 0.25);
  EXPECT_EQ(back.color.references, (std::vector<std::string>{"", "view 1", "example 2"}));
  EXPECT_EQ(back.overlay, true);
  EXPECT_EQ(back.pose.source, "example");
  EXPECT_EQ(back.pose.example, 2);
  EXPECT_EQ(back.pose.time, 0.75);
  EXPECT_EQ(back.pose.duration, 3.5);
  EXPECT_EQ(back.pose.poseFile, "/data/pose.dmat");
  ASSERT_TRUE(back.pose.bones.has_value());
  ASSERT_EQ(back.pose.bones->size(), 1u);
  EXPECT_EQ((*back.pose.bones)[0].bone, 1);
  EXPECT_EQ((*back.pose.bones)[0].rotation.twist, 30);
  EXPECT_EQ((*back.pose.bones)[0].rotation.bend, -20);
  EXPECT_EQ((*back.pose.bones)[0].rotation.side, 5);
  EXPECT_EQ(back.truth, "/data/truth.obj");
  EXPECT_EQ(back.truthSequence, "/data/frames");
  EXPECT_EQ(back.obj, "/data/shown.obj");
  ASSERT_TRUE(back.camera.center.has_value());
  EXPECT_EQ(*back.camera.center, Eigen::Vector3d(1, -2, 0.5));
  EXPECT_EQ(back.camera.distance, 4.5);
  EXPECT_EQ(back.camera.yaw, 30);
  EXPECT_EQ(back.camera.pitch, -15);
  EXPECT_EQ(back.camera.zoom, 2);
  EXPECT_EQ(back.camera.orthographic, true);
  EXPECT_EQ(back.display.skeleton, false);
  EXPECT_EQ(back.display.mesh, true);
  EXPECT_EQ(back.display.wireframe, true);
  EXPECT_EQ(back.display.flat, false);
  EXPECT_EQ(back.display.skeletonOnTop, false);
  EXPECT_EQ(back.display.skeletonStyle, "thin");
  EXPECT_EQ(back.display.boneLabels, "off");
  EXPECT_EQ(back.slice.on, true);
  EXPECT_EQ(back.slice.at, 0.25);
  EXPECT_EQ(back.slice.tilt, Eigen::Vector2d(20, -10));
  // Written again: the same text.
  EXPECT_EQ(experimentFileJson(back), text);
}

TEST(ExperimentFile, LeftOutKeysAreUnsetAndPathsAreRelativeToTheFile) {
  const ExperimentFile e = parseExperimentFile(
      R"({"character": "hand", "truth": "../t.obj", "pose": {"pose_file": "p.dmat"}})", "e.json", "/base/dir");
  EXPECT_EQ(e.characters, std::vector<std::string>{"/base/dir/hand"});
  EXPECT_EQ(e.truth, "/base/t.obj");
  EXPECT_EQ(e.pose.poseFile, "/base/dir/p.dmat");
  EXPECT_FALSE(e.obj.has_value());
  EXPECT_FALSE(e.color.mode.has_value());
  EXPECT_FALSE(e.evaluation.poses.has_value());
  EXPECT_TRUE(e.methods.empty());
  EXPECT_EQ(e.version, 2) << "no version: the current one";
  EXPECT_EQ(parseExperimentFile("{\"version\": 1}", "e.json", "/").version, 1);
  // "stress_bones": "all" is the empty list; "deformers" as one method-list string.
  const ExperimentFile s =
      parseExperimentFile(R"json({"stress_bones": "all", "deformers": "lbs,dqs(x=1)"})json", "e.json", "/");
  ASSERT_TRUE(s.evaluation.stressBones.has_value());
  EXPECT_TRUE(s.evaluation.stressBones->empty());
  ASSERT_EQ(s.methods.size(), 2u);
  EXPECT_EQ(s.methods[1].deformer.parameters, std::vector<std::string>{"x=1"});
}

TEST(ExperimentFile, UnknownKeysAndBadValuesNameTheFileTheLineAndThePath) {
  struct Case {
    std::string text, expected;
  };
  for (const Case& c : std::vector<Case>{
           {"{\n  \"colour\": {}\n}", "e.json:2: \"colour\": unknown key (version, characters, character,"},
           {"{\n  // a comment \"color\": {\n  \"color\": {\n    \"mode\": \"weights\",\n    \"hii\": 1}}",
            "e.json:5: \"color.hii\": unknown key (mode, bone, reference, fixed_range, lo, hi, references, "
            "checker_scale)"},
           {"{\"display\": {\n\"skeleton_style\": \"bold\"}}",
            "e.json:2: \"display.skeleton_style\": is \"bold\", not one of auto, thin, full"},
           {"{\"camera\": {\"pitch\": 95}}", "e.json:1: \"camera.pitch\": 95 is outside [-89, 89]"},
           {"{\"camera\": {\n\"center\": [1, 2]}}", "e.json:2: \"camera.center\": must be a list of 3 numbers"},
           {"{\"views\": [\n  {\"deformer\": \"lbs\"},\n  {\"deformer\": \"dqs\", \"solvr\": 1}]}",
            "e.json:3: \"views[1].solvr\": unknown key (handles, solver, deformer)"},
           {"{\"methods\": [{\n  \"solver\": {\"name\": \"bbw\",\n    \"parameters\": {\"order\": [2]}}}]}",
            "e.json:3: \"methods[0].solver.parameters.order\": a parameter value must be"},
           {"{\"pose\": {\"bones\": [{\"bone\": 1},\n {\"bone\": 2.5}]}}",
            "e.json:2: \"pose.bones[1].bone\": must be an integer"},
           {"{\"character\": \"a\", \"characters\": [\"b\"]}", "\"character\": give \"characters\" or \"character\""},
           {"{\"overlay\": 1}", "e.json:1: \"overlay\": must be true or false"},
           {"{\"slice\": {\n\"at\": 1.5}}", "e.json:2: \"slice.at\": 1.5 is outside [0, 1]"},
           {"{\"slice\": {\"tilt\": [90, 0]}}", "e.json:1: \"slice.tilt\": has a number outside [-89, 89]"},
           {"{\"slice\": {\"tilt\": 5}}", "e.json:1: \"slice.tilt\": must be a list of 2 numbers"},
           {"{\n\n\"poses\": []}", "e.json:3: \"poses\": is empty"},
       }) {
    EXPECT_NE(messageOf(c.text).find(c.expected), std::string::npos) << c.text << "\n -> " << messageOf(c.text);
  }
}
