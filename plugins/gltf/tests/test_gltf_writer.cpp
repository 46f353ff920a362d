// The glTF writer: round trips read(write(x)) reproduce the deformation to 1e-6 of
// the bounding-box diagonal (float32 storage), and every written file keeps the
// validator's rules that can be checked offline (accessors inside their views,
// views inside the buffer, min/max on positions, weights summing to 1).
#include <gtest/gtest.h>

#include <tiny_gltf.h>

#include <filesystem>
#include <set>

#include "deformer_fixtures.h"
#include "gltf_reader.h"
#include "gltf_test_models.h"
#include "gltf_writer.h"
#include "scratch_folder.h"
#include "skinning/node_animation.h"
#include "skinning/synthetic.h"

using namespace skinning;
namespace fs = std::filesystem;

namespace {

// A tube with translating and scaling joints in its animation, and ramp weights.
struct Exported {
  SyntheticCharacter tube = makeTube(TubeOptions{.bones = 3, .frames = 4});
  Eigen::MatrixXd W = test::tubeRampWeights(tube, 0.3);
  std::vector<double> times;
  std::vector<PoseParameters> poses;

  Exported() {
    const Animation& a = *tube.character.animation;
    const int K = tube.character.skeleton.boneCount();
    for (int f = 0; f < 7; ++f) {
      const double t = 0.25 * f;
      PoseParameters p = a.sample(t, 1.5);
      p.translation.assign(K, Eigen::Vector3d::Zero());
      p.translation[0] = Eigen::Vector3d(0.1 * t, 0.3 * t, 0);  // a moving root
      p.translation[1] = Eigen::Vector3d(0.05 * t, 0, 0);       // a joint that slides
      p.stretch.assign(K, Eigen::Matrix3d::Identity());
      p.stretch[2] = Eigen::Vector3d(1 + 0.2 * t, 1, 1 - 0.1 * t).asDiagonal();  // a joint that scales
      times.push_back(t);
      poses.push_back(p);
    }
  }
  CharacterExport skinned() const { return CharacterExport{tube.character, W, times, poses, {}, "lbs", {}, 1.0}; }
};

double maxRowDistance(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).rowwise().norm().maxCoeff();
}

tinygltf::Model load(const fs::path& file) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string error, warning;
  const bool ok = file.extension() == ".glb" ? loader.LoadBinaryFromFile(&model, &error, &warning, file.string())
                                             : loader.LoadASCIIFromFile(&model, &error, &warning, file.string());
  EXPECT_TRUE(ok) << error;
  return model;
}

// The offline part of the Khronos validator's rules that the writer must keep.
void expectValid(const tinygltf::Model& m) {
  ASSERT_EQ(m.buffers.size(), 1u);
  for (const auto& view : m.bufferViews) {
    EXPECT_LE(view.byteOffset + view.byteLength, m.buffers[0].data.size());
    EXPECT_EQ(view.byteOffset % 4, 0u);
  }
  for (const auto& a : m.accessors) {
    const auto& view = m.bufferViews[a.bufferView];
    const std::size_t element =
        tinygltf::GetComponentSizeInBytes(a.componentType) * tinygltf::GetNumComponentsInType(a.type);
    EXPECT_LE(a.byteOffset + a.count * element, view.byteLength);
  }
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) {
      std::vector<int> positions{p.attributes.at("POSITION")};
      for (const auto& target : p.targets) positions.push_back(target.at("POSITION"));
      for (int index : positions) {
        const auto& a = m.accessors[index];
        ASSERT_EQ(a.minValues.size(), 3u);
        ASSERT_EQ(a.maxValues.size(), 3u);
        const float* v =
            reinterpret_cast<const float*>(m.buffers[0].data.data() + m.bufferViews[a.bufferView].byteOffset);
        for (std::size_t i = 0; i < a.count; ++i)
          for (int c = 0; c < 3; ++c) {
            EXPECT_GE(v[3 * i + c], a.minValues[c]);
            EXPECT_LE(v[3 * i + c], a.maxValues[c]);
          }
      }
      for (int set = 0; p.attributes.count("WEIGHTS_" + std::to_string(set)); ++set) {
      }
      if (!p.attributes.count("WEIGHTS_0")) continue;
      const auto& a = m.accessors[p.attributes.at("WEIGHTS_0")];
      std::vector<double> sums(a.count, 0.0);
      for (int set = 0; p.attributes.count("WEIGHTS_" + std::to_string(set)); ++set) {
        const auto& w = m.accessors[p.attributes.at("WEIGHTS_" + std::to_string(set))];
        const float* v =
            reinterpret_cast<const float*>(m.buffers[0].data.data() + m.bufferViews[w.bufferView].byteOffset);
        for (std::size_t i = 0; i < w.count; ++i) sums[i] += v[4 * i] + v[4 * i + 1] + v[4 * i + 2] + v[4 * i + 3];
      }
      for (double s : sums) EXPECT_NEAR(s, 1.0, 2e-7);
    }
}

}  // namespace

TEST(GltfWriter, SkinnedRoundTripReproducesTheDeformationInBothContainers) {
  const test::ScratchFolder scratch("gltf_writer");
  const Exported x;
  const Character& c = x.tube.character;
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  for (const std::string name : {"tube.glb", "tube.gltf"}) {
    SCOPED_TRACE(name);
    const fs::path file = scratch / name;
    plugins::GltfWriter().write(file, x.skinned());
    expectValid(load(file));
    WarningCollector quiet;
    const Character back = plugins::GltfReader().read(file);
    ASSERT_EQ(back.mesh.vertexCount(), c.mesh.vertexCount());
    ASSERT_EQ(back.mesh.F, c.mesh.F);
    ASSERT_EQ(back.skeleton.boneCount(), c.skeleton.boneCount());
    EXPECT_LT(maxRowDistance(back.mesh.V, c.mesh.V), 1e-6 * diagonal);
    ASSERT_TRUE(back.weights.has_value());
    EXPECT_LT((*back.weights - x.W).cwiseAbs().maxCoeff(), 1e-6);
    ASSERT_EQ(back.clips.size(), 1u);
    const PoseClip& clip = *back.clips[0].clip;
    EXPECT_NEAR(clip.duration(), x.times.back(), 1e-6);
    for (std::size_t f = 0; f < x.times.size(); ++f) {
      const Eigen::MatrixXd expected = test::denseAffineLbs(c.mesh.V, x.W, forwardKinematics(c.skeleton, x.poses[f]));
      const Eigen::MatrixXd actual =
          test::denseAffineLbs(back.mesh.V, *back.weights, forwardKinematics(back.skeleton, clip.at(x.times[f])));
      EXPECT_LT(maxRowDistance(actual, expected), 1e-6 * diagonal) << "frame " << f;
    }
  }
}

TEST(GltfWriter, BakedFramesBecomeMorphTargetsShownOneAtATime) {
  const test::ScratchFolder scratch("gltf_writer");
  const Exported x;
  const Character& c = x.tube.character;
  CharacterExport baked = x.skinned();
  baked.method = "dqs";
  for (const auto& p : x.poses)
    baked.frames.push_back(test::denseAffineLbs(c.mesh.V, x.W, forwardKinematics(c.skeleton, p)));
  const fs::path file = scratch / "baked.glb";
  plugins::GltfWriter().write(file, baked);
  const tinygltf::Model m = load(file);
  expectValid(m);
  ASSERT_EQ(m.meshes.size(), 1u);
  const auto& primitive = m.meshes[0].primitives[0];
  ASSERT_EQ(primitive.targets.size(), x.times.size());
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  for (std::size_t f = 0; f < baked.frames.size(); ++f) {
    const auto& a = m.accessors[primitive.targets[f].at("POSITION")];
    const float* d = reinterpret_cast<const float*>(m.buffers[0].data.data() + m.bufferViews[a.bufferView].byteOffset);
    double worst = 0;
    for (Eigen::Index i = 0; i < c.mesh.vertexCount(); ++i)
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(c.mesh.V(i, k) + d[3 * i + k] - baked.frames[f](i, k)));
    EXPECT_LT(worst, 1e-6 * diagonal) << "frame " << f;
  }
  ASSERT_EQ(m.animations.size(), 1u);
  EXPECT_EQ(m.animations[0].channels[0].target_path, "weights");
  EXPECT_NE(m.asset.generator.find("dqs"), std::string::npos);
}

TEST(GltfWriter, AFailedWriteLeavesNoFileAndBadRequestsAreErrors) {
  const test::ScratchFolder scratch("gltf_writer");
  const Exported x;
  CharacterExport bad = x.skinned();
  bad.weights = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(plugins::GltfWriter().write(scratch / "bad.glb", bad), Error);
  CharacterExport unordered = x.skinned();
  std::swap(unordered.times[1], unordered.times[2]);
  EXPECT_THROW(plugins::GltfWriter().write(scratch / "bad.glb", unordered), Error);
  EXPECT_FALSE(fs::exists(scratch / "bad.glb"));
  EXPECT_THROW(plugins::GltfWriter().write("/dev/full", x.skinned()), Error);
}

// Exporting a file's clips keeps their keys and interpolation: re-read, the export
// replays the source at any time, not only at its keys (STEP, LINEAR and
// CUBICSPLINE tracks, a translating hip, a scaling joint), stretched in time too.
TEST(GltfWriter, KeptClipsReplayTheSourceBetweenKeysForEveryInterpolation) {
  const test::ScratchFolder scratch("gltf_writer_kept");
  WarningCollector quiet;
  const fs::path source =
      gltf_test::write(gltf_test::makeCharacter(), scratch.path(), "source", gltf_test::Container::kGlb);
  const Character c = plugins::GltfReader().read(source);
  ASSERT_TRUE(c.weights.has_value());
  std::vector<std::shared_ptr<const NodeAnimation>> clips;
  std::set<Interpolation> kinds;
  for (const auto& clip : c.clips) {
    clips.push_back(std::dynamic_pointer_cast<const NodeAnimation>(clip.clip));
    ASSERT_NE(clips.back(), nullptr);
    for (const NodeTracks& t : clips.back()->tracks())
      for (Interpolation i : {t.translation.interpolation, t.rotation.interpolation, t.scale.interpolation}) {
        if (!t.empty()) kinds.insert(i);
      }
  }
  ASSERT_EQ(kinds.size(), 3u) << "the source has STEP, LINEAR and CUBICSPLINE tracks";
  const double diagonal = boundingBoxDiagonal(c.mesh.V);
  const PoseParameters rest = PoseParameters::rest(c.skeleton.boneCount());
  for (const double scale : {1.0, 2.0}) {
    SCOPED_TRACE("time scale " + std::to_string(scale));
    const fs::path file = scratch / ("kept" + std::to_string(static_cast<int>(scale)) + ".glb");
    plugins::GltfWriter().write(file,
                                CharacterExport{c, *c.weights, {0.0, 1.0}, {rest, rest}, {}, "lbs", clips, scale});
    expectValid(load(file));
    const Character back = plugins::GltfReader().read(file);
    ASSERT_EQ(back.clips.size(), c.clips.size());
    ASSERT_EQ(back.skeleton.boneCount(), c.skeleton.boneCount());
    ASSERT_TRUE(back.weights.has_value());
    for (std::size_t i = 0; i < clips.size(); ++i) {
      const auto& kept = dynamic_cast<const NodeAnimation&>(*back.clips[i].clip);
      EXPECT_EQ(back.clips[i].name, c.clips[i].name);
      EXPECT_NEAR(kept.duration(), scale * clips[i]->duration(), 1e-6);
      for (int j = 0; j < 41; ++j) {
        const double t = clips[i]->duration() * (j + 0.37) / 41;  // between keys
        const Eigen::MatrixXd expected =
            test::denseAffineLbs(c.mesh.V, *c.weights, forwardKinematics(c.skeleton, clips[i]->at(t)));
        const Eigen::MatrixXd actual =
            test::denseAffineLbs(back.mesh.V, *back.weights, forwardKinematics(back.skeleton, kept.at(scale * t)));
        EXPECT_LT(maxRowDistance(actual, expected), 1e-6 * diagonal) << "clip " << i << " at " << t << " s";
      }
    }
  }
}
