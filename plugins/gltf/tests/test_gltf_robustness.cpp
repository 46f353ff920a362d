// Malformed input in bulk (random truncations and mutations of small valid files: every read succeeds or throws
// skinning::Error, nothing else, never a crash), and the read speed against OBJ.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <random>

#include <sys/stat.h>

#include <nlohmann/json.hpp>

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

// The message of reading `file`, which must fail with a FileError naming the file.
std::string failureOf(const fs::path& file) {
  WarningCollector quiet;
  try {
    plugins::GltfReader().read(file);
  } catch (const FileError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    return message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << file << " was read";
  return {};
}

// A GLB file of one JSON chunk (buffers embedded as data URIs), the JSON padded with spaces to 4 bytes.
std::string glbOf(std::string json) {
  while (json.size() % 4) json += ' ';
  std::string glb = "glTF";
  auto put32 = [&](std::uint32_t x) {
    for (int i = 0; i < 4; ++i) glb += static_cast<char>((x >> (8 * i)) & 0xFF);
  };
  put32(2);
  put32(static_cast<std::uint32_t>(12 + 8 + json.size()));
  put32(static_cast<std::uint32_t>(json.size()));
  put32(0x4E4F534Au);
  return glb + json;
}

// The generated character as embedded .gltf text, changed by `edit` (a JSON document) and written as `name`.
fs::path editedGltf(const ScratchFolder& dir, const std::string& name,
                    const std::function<void(nlohmann::json&)>& edit) {
  const fs::path source = gt::write(gt::makeCharacter(), dir.path(), name + "_source", gt::Container::kGltfEmbedded);
  nlohmann::json document = nlohmann::json::parse(slurp(source));
  edit(document);
  const fs::path file = dir.path() / (name + ".gltf");
  spit(file, document.dump());
  return file;
}

// A legal file whose extras nest 30,000 levels deep: refused before any recursive parser sees it (tinygltf's
// overflowed the stack), as .gltf and as .glb; 500 levels still read.
TEST(GltfPreflight, DeepJsonNestingIsRefusedBeforeParsing) {
  const ScratchFolder dir("gltf_deep");
  const std::string text = slurp(gt::write(gt::makeCharacter(), dir.path(), "plain", gt::Container::kGltfEmbedded));
  const std::size_t brace = text.find('{');
  auto nested = [&](int depth) {
    return text.substr(0, brace + 1) + "\"extras\":" + std::string(depth, '[') + std::string(depth, ']') + "," +
           text.substr(brace + 1);
  };
  spit(dir / "deep.gltf", nested(30000));
  EXPECT_NE(failureOf(dir / "deep.gltf").find("nests deeper than 1000 levels"), std::string::npos);
  spit(dir / "fine.gltf", nested(500));
  WarningCollector quiet;
  EXPECT_GT(plugins::GltfReader().read(dir / "fine.gltf").mesh.vertexCount(), 0);
  // The same JSON in a GLB container (buffer embedded as a data URI, so one chunk).
  spit(dir / "deep.glb", glbOf(nested(30000)));
  EXPECT_NE(failureOf(dir / "deep.glb").find("nests deeper than 1000 levels"), std::string::npos);
}

// Integers tinygltf would replace with defaults or wrap are refused with their JSON path.
TEST(GltfPreflight, OutOfRangeIntegersAreRefusedByPath) {
  const ScratchFolder dir("gltf_integers");
  struct Case {
    const char* name;
    std::function<void(nlohmann::json&)> edit;
    const char* expected;
  };
  const std::vector<Case> cases{
      {"negative_offset", [](nlohmann::json& d) { d["accessors"][0]["byteOffset"] = -12; },
       "accessors[0].byteOffset is -12"},
      {"negative_view", [](nlohmann::json& d) { d["accessors"][0]["bufferView"] = -5; },
       "accessors[0].bufferView is -5"},
      {"huge_offset", [](nlohmann::json& d) { d["bufferViews"][0]["byteOffset"] = 18446744073709551615ull; },
       "bufferViews[0].byteOffset is 18446744073709551615"},
      {"wrapped_attribute",
       [](nlohmann::json& d) { d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 4294967298ull; },
       "meshes[0].primitives[0].attributes.POSITION is 4294967298"},
      {"wrapped_child", [](nlohmann::json& d) { d["nodes"][0]["children"][0] = 4294967299ull; },
       "nodes[0].children[0] is 4294967299"},
      {"wrapped_joint", [](nlohmann::json& d) { d["skins"][0]["joints"][1] = 4294967299ull; },
       "skins[0].joints[1] is 4294967299"},
      {"fraction", [](nlohmann::json& d) { d["nodes"][0]["mesh"] = 0.5; }, "nodes[0].mesh is 0.5"},
      {"draco", [](nlohmann::json& d) { d["extensionsRequired"] = {"KHR_draco_mesh_compression"}; },
       "requires the extension KHR_draco_mesh_compression"},
      {"version3", [](nlohmann::json& d) { d["asset"]["version"] = "3.0"; },
       "asset.version is '3.0'; only glTF 2.x is supported"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string message = failureOf(editedGltf(dir, c.name, c.edit));
    EXPECT_NE(message.find(c.expected), std::string::npos) << message;
  }
  // Negative numbers inside extras are anyone's business; a harmless required extension is fine.
  WarningCollector quiet;
  const fs::path fine = editedGltf(dir, "fine", [](nlohmann::json& d) {
    d["extras"] = {{"bufferView", -1}, {"children", {-4}}};
    d["extensionsRequired"] = {"KHR_materials_unlit"};
  });
  EXPECT_GT(plugins::GltfReader().read(fine).mesh.vertexCount(), 0);
}

// A buffer URI naming a FIFO or a folder is refused at once, naming it (a FIFO used to block forever, a folder
// gave "std::bad_alloc").
TEST(GltfPreflight, BuffersAreReadOnlyFromRegularFiles) {
  const ScratchFolder dir("gltf_special");
  const fs::path main = gt::write(gt::makeCharacter(), dir.path(), "external", gt::Container::kGltfExternal);
  nlohmann::json document = nlohmann::json::parse(slurp(main));
  ASSERT_TRUE(document["buffers"][0].contains("uri"));
  ASSERT_EQ(::mkfifo((dir / "pipe.bin").c_str(), 0600), 0);
  fs::create_directories(dir / "folder.bin");
  for (const std::string uri : {"pipe.bin", "folder.bin"}) {
    SCOPED_TRACE(uri);
    document["buffers"][0]["uri"] = uri;
    spit(dir / "special.gltf", document.dump());
    const std::string message = failureOf(dir / "special.gltf");
    EXPECT_NE(message.find(uri), std::string::npos) << message;
    EXPECT_NE(message.find(uri == "pipe.bin" ? "not a regular file" : "is a folder"), std::string::npos) << message;
  }
  // An image URI naming the FIFO: images are never decoded, but their files are read, and this one must not hang.
  document["buffers"][0]["uri"] = "external.bin";
  document["images"] = nlohmann::json::array({{{"uri", "pipe.bin"}, {"mimeType", "image/png"}}});
  spit(dir / "image.gltf", document.dump());
  {
    WarningCollector quiet;
    const auto start = std::chrono::steady_clock::now();
    try {
      plugins::GltfReader().read(dir / "image.gltf");
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("pipe.bin"), std::string::npos) << e.what();
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  }
  document.erase("images");
  document["buffers"][0]["uri"] = (dir / "external.bin").string();  // absolute
  spit(dir / "absolute.gltf", document.dump());
  EXPECT_NE(failureOf(dir / "absolute.gltf").find("buffers[0].uri is the absolute path"), std::string::npos);
  ASSERT_EQ(::mkfifo((dir / "pipe.gltf").c_str(), 0600), 0);
  EXPECT_NE(failureOf(dir / "pipe.gltf").find("not a regular file"), std::string::npos);
}

// Structure mutations of the JSON (not of its bytes): a number anywhere replaced by an extreme one, a key removed,
// an array element duplicated, a value's type changed; written as .gltf and as .glb. Every read gives a character or
// a FileError naming the file, nothing else and never a crash (fixed seed, 400 mutants).
TEST(GltfRobustness, JsonStructureMutationsReadOrThrowFileError) {
  const ScratchFolder dir("gltf_structure");
  const fs::path source = gt::write(gt::makeCharacter(), dir.path(), "source", gt::Container::kGltfEmbedded);
  const nlohmann::json original = nlohmann::json::parse(slurp(source));
  std::mt19937 random(20261221);
  // Every value of the document by JSON pointer, outside the buffers (their data URIs are the geometry's bytes).
  std::vector<nlohmann::json::json_pointer> values;
  std::function<void(const nlohmann::json&, const nlohmann::json::json_pointer&)> collect =
      [&](const nlohmann::json& node, const nlohmann::json::json_pointer& at) {
        if (at.to_string() == "/buffers") return;
        if (!at.empty()) values.push_back(at);
        if (node.is_object())
          for (const auto& [key, value] : node.items()) collect(value, at / key);
        if (node.is_array())
          for (std::size_t i = 0; i < node.size(); ++i) collect(node[i], at / i);
      };
  collect(original, nlohmann::json::json_pointer());
  ASSERT_GT(values.size(), 100u);
  const std::vector<nlohmann::json> extremes{-1,
                                             0,
                                             1,
                                             2147483648ll,
                                             4294967299ll,
                                             18446744073709551615ull,
                                             1e300,
                                             -0.5,
                                             "text",
                                             nullptr,
                                             nlohmann::json::array(),
                                             nlohmann::json::object()};
  int read = 0, refused = 0;
  for (int m = 0; m < 400; ++m) {
    nlohmann::json mutant = original;
    const auto& at = values[random() % values.size()];
    const int kind = static_cast<int>(random() % 3);
    if (kind == 0) {
      mutant[at] = extremes[random() % extremes.size()];
    } else if (kind == 1) {
      const auto parent = at.parent_pointer();
      if (mutant[parent].is_object())
        mutant[parent].erase(at.back());
      else
        mutant[parent].erase(static_cast<std::size_t>(std::stoul(at.back())));
    } else {
      const auto parent = at.parent_pointer();
      if (mutant[parent].is_array())
        mutant[parent].push_back(mutant[at]);
      else
        mutant[at] = nlohmann::json::array({mutant[at]});
    }
    const std::string json = mutant.dump();
    const fs::path file = dir / ("mutant" + std::string(m % 2 ? ".glb" : ".gltf"));
    spit(file, m % 2 ? glbOf(json) : json);
    WarningCollector quiet;
    try {
      const Character c = plugins::GltfReader().read(file);
      ASSERT_TRUE(c.mesh.V.allFinite()) << at.to_string();
      ++read;
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << at.to_string() << ": " << e.what();
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutation " << m << " at " << at.to_string() << ": not a FileError: " << e.what();
    }
  }
  std::printf("glTF structure mutations: %d read, %d refused\n", read, refused);
  EXPECT_GT(read, 0);
  EXPECT_GT(refused, 0);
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
