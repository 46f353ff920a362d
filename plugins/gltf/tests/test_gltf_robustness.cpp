// Malformed input in bulk (random truncations and mutations of small valid files: every read succeeds or throws
// skinning::Error, nothing else, never a crash), and the read speed against OBJ.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <random>

#include "gltf_reader.h"
#include "gltf_test_models.h"
#include "scratch_folder.h"
#include "skinning/animation.h"
#include "skinning/error.h"
#include "skinning/io/obj.h"

namespace {

using namespace skinning;
namespace fs = std::filesystem;
namespace gt = skinning::gltf_test;
using skinning::test::ScratchFolder;

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void spit(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Images are never decoded, whatever their bufferView says (tinygltf hands the loader callback a pointer into the
// buffer without checking the view's range; the reader's callback ignores it).
TEST(GltfRobustness, ImagesAreIgnoredEvenWhenTheirBufferViewIsBroken) {
  const ScratchFolder dir("gltf_image");
  tinygltf::Model model = gt::makeCharacter();
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = 1 << 30;
  view.byteLength = 16;
  model.bufferViews.push_back(view);
  tinygltf::Image image;
  image.name = "broken";
  image.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
  image.mimeType = "image/png";
  model.images.push_back(image);
  const fs::path file = gt::write(model, dir.path(), "image", gt::Container::kGlb);
  WarningCollector quiet;
  const Character c = plugins::GltfReader().read(file);
  EXPECT_GT(c.mesh.vertexCount(), 0);
}

// What a successful read must satisfy whatever the file was.
void expectConsistent(const Character& c) {
  ASSERT_TRUE(c.mesh.V.allFinite());
  ASSERT_GT(c.mesh.faceCount(), 0);
  ASSERT_GE(c.mesh.F.minCoeff(), 0);
  ASSERT_LT(c.mesh.F.maxCoeff(), c.mesh.vertexCount());
  if (c.weights) {
    ASSERT_EQ(c.weights->rows(), c.mesh.vertexCount());
    ASSERT_EQ(c.weights->cols(), c.skeleton.boneCount());
    ASSERT_LT((c.weights->rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-9);
  }
  ASSERT_EQ(static_cast<int>(c.boneNames.size()), c.skeleton.boneCount());
  for (const auto& clip : c.clips) {
    ASSERT_EQ(clip.clip->boneCount(), c.skeleton.boneCount());
    for (double t : {0.0, 0.5 * clip.clip->duration(), clip.clip->duration()}) {
      try {
        forwardKinematics(c.skeleton, clip.clip->at(t));
      } catch (const Error&) {
        // A clip may be unusable at some instant (e.g. a cubic spline through a zero quaternion): an Error is fine.
      }
    }
  }
}

enum class Outcome { kRead, kError, kOther };

Outcome tryRead(const fs::path& file, std::string& other) {
  try {
    const Character c = plugins::GltfReader().read(file);
    expectConsistent(c);
    return Outcome::kRead;
  } catch (const FileError& e) {
    if (e.file() == file.string()) return Outcome::kError;
    other = std::string("a FileError naming another file: ") + e.what();
    return Outcome::kOther;
  } catch (const Error& e) {
    other = std::string("an Error that is not a FileError: ") + e.what();
    return Outcome::kOther;
  } catch (const std::exception& e) {
    other = e.what();
    return Outcome::kOther;
  } catch (...) {
    other = "a non-exception";
    return Outcome::kOther;
  }
}

TEST(GltfRobustness, RandomTruncationsAndMutationsReadOrThrowError) {
  const ScratchFolder dir("gltf_fuzz");
  gt::CharacterOptions small;
  small.rings = 5;
  small.sides = 4;
  const tinygltf::Model model = gt::makeCharacter(small);
  const fs::path glb = gt::write(model, dir.path(), "g", gt::Container::kGlb);
  const fs::path embedded = gt::write(model, dir.path(), "e", gt::Container::kGltfEmbedded);
  const fs::path external = gt::write(model, dir.path(), "x", gt::Container::kGltfExternal);
  const fs::path bin = dir.path() / "x.bin";
  const std::string originals[] = {slurp(glb), slurp(embedded), slurp(external), slurp(bin)};
  const fs::path targets[] = {glb, embedded, external, bin};
  const fs::path readers[] = {glb, embedded, external, external};
  const char* replacements[] = {"-1",    "0",     "1",          "2",     "3",
                                "7",     "65535", "4294967295", "1e308", "-0.5",
                                "\"x\"", "[]",    "null",       "{}",    "99999999999999999999"};

  WarningCollector quiet;
  // SKINNING_GLTF_FUZZ_SEED / SKINNING_GLTF_FUZZ_ITERATIONS run other or longer sequences by hand.
  const char* seed = std::getenv("SKINNING_GLTF_FUZZ_SEED");
  const char* iterations = std::getenv("SKINNING_GLTF_FUZZ_ITERATIONS");
  std::mt19937 rng(seed ? static_cast<unsigned>(std::stoul(seed)) : 20240611u);
  int counts[3] = {0, 0, 0};
  const int kIterations = iterations ? std::stoi(iterations) : 2400;
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    const int which = static_cast<int>(rng() % 4);
    for (int i = 0; i < 4; ++i) spit(targets[i], originals[i]);  // restore all, then damage one
    std::string bytes = originals[which];
    const int kind = static_cast<int>(rng() % 4);
    std::string mutation;
    if (kind == 0) {  // truncation
      const std::size_t at = rng() % bytes.size();
      bytes.resize(at);
      mutation = "truncated to " + std::to_string(at);
    } else if (kind == 1) {  // random bytes
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = static_cast<char>(rng() % 256);
      mutation = std::to_string(flips) + " random bytes";
    } else if (kind == 2) {  // one digit changed (keeps every length: GLB chunks stay well-formed)
      std::vector<std::size_t> digits;
      for (std::size_t i = 0; i < bytes.size(); ++i)
        if (bytes[i] >= '0' && bytes[i] <= '9') digits.push_back(i);
      if (!digits.empty()) bytes[digits[rng() % digits.size()]] = static_cast<char>('0' + rng() % 10);
      mutation = "a digit changed";
    } else {  // a number token replaced (text files)
      std::vector<std::pair<std::size_t, std::size_t>> numbers;
      for (std::size_t i = 0; i < bytes.size();) {
        if ((bytes[i] >= '0' && bytes[i] <= '9') || bytes[i] == '-') {
          std::size_t j = i;
          while (j < bytes.size() && std::string("0123456789.eE+-").find(bytes[j]) != std::string::npos) ++j;
          numbers.emplace_back(i, j - i);
          i = j;
        } else {
          ++i;
        }
      }
      if (!numbers.empty() && which != 3) {
        const auto [at, length] = numbers[rng() % numbers.size()];
        bytes.replace(at, length, replacements[rng() % std::size(replacements)]);
      }
      mutation = "a number replaced";
    }
    spit(targets[which], bytes);
    std::string other;
    const Outcome outcome = tryRead(readers[which], other);
    ++counts[static_cast<int>(outcome)];
    ASSERT_NE(outcome, Outcome::kOther) << "iteration " << iteration << " (" << targets[which].filename().string()
                                        << ", " << mutation << "): " << other;
  }
  std::cout << "mutated files: " << counts[0] << " read, " << counts[1] << " refused with an Error\n";
  EXPECT_GT(counts[1], kIterations / 4);
  EXPECT_GT(counts[0], 0);
}

double bestSeconds(int repeats, const std::function<void()>& work) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    work();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

TEST(GltfSpeed, HundredThousandVerticesAgainstObj) {
  const ScratchFolder dir("gltf_speed");
  gt::CharacterOptions big;
  big.rings = 317;
  big.sides = 316;
  big.extraJoints = 15;  // K = 20
  const tinygltf::Model model = gt::makeCharacter(big);
  const fs::path glb = gt::write(model, dir.path(), "big", gt::Container::kGlb);
  const fs::path gltf = gt::write(model, dir.path(), "big", gt::Container::kGltfExternal);
  const Character c = plugins::GltfReader().read(glb);
  ASSERT_GE(c.mesh.vertexCount(), 100000);
  const fs::path obj = dir.path() / "big.obj";
  io::writeObj(obj, c.mesh.V, c.mesh.F);
  WarningCollector quiet;
  const double glbSeconds = bestSeconds(3, [&] { plugins::GltfReader().read(glb); });
  const double gltfSeconds = bestSeconds(3, [&] { plugins::GltfReader().read(gltf); });
  const double objSeconds = bestSeconds(3, [&] { io::readObj(obj); });
  std::cout << c.mesh.vertexCount() << " vertices, " << c.mesh.faceCount() << " faces, " << c.skeleton.boneCount()
            << " bones: .glb (" << fs::file_size(glb) / 1e6 << " MB) " << 1e3 * glbSeconds << " ms, .gltf+.bin "
            << 1e3 * gltfSeconds << " ms, OBJ (readObj) " << 1e3 * objSeconds << " ms (" << fs::file_size(obj) / 1e6
            << " MB); glb/obj " << glbSeconds / objSeconds << "\n";
  RecordProperty("glb_ms", std::to_string(1e3 * glbSeconds));
  RecordProperty("gltf_ms", std::to_string(1e3 * gltfSeconds));
  RecordProperty("obj_ms", std::to_string(1e3 * objSeconds));
  EXPECT_LT(glbSeconds, 2 * objSeconds) << "the issue asks for less than twice the OBJ time";
}

}  // namespace
