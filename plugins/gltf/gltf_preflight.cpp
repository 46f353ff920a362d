#include "gltf_preflight.h"

#include <sys/stat.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "skinning/error.h"

namespace skinning::plugins::gltf {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr std::uint64_t kMaxFileBytes = 0xFFFFFFFFull;  // tinygltf's loaders take 32-bit lengths
const std::string kConvert =
    "; only glTF 2.0 is supported: convert it, e.g. with the Khronos glTF 1.0-to-2.0 converter";

// Why `path` cannot be read as an input, or "" (a regular file within the cap).
std::string notReadable(const std::string& path, std::uint64_t& size) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::string("cannot be read (") + std::strerror(errno) + ")";
  if (S_ISDIR(st.st_mode)) return "is a folder, not a file";
  if (!S_ISREG(st.st_mode)) return "is not a regular file (a FIFO, device or socket); only files are read";
  size = static_cast<std::uint64_t>(st.st_size);
  if (size > kMaxFileBytes) return "is larger than 4 GiB";
  return {};
}

bool readBytes(const std::string& path, std::uint64_t size, std::vector<unsigned char>& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  out.resize(static_cast<std::size_t>(size));
  in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(size));
  return static_cast<std::uint64_t>(in.gcount()) == size;
}

// The deepest nesting of [ and { outside strings, failing as soon as it passes the cap.
void checkDepth(const std::string& file, const char* text, std::size_t length) {
  int depth = 0;
  bool inString = false, escaped = false;
  for (std::size_t i = 0; i < length; ++i) {
    const char c = text[i];
    if (inString) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxJsonDepth)
        throw FileError(file, 0,
                        "its JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels (at byte " +
                            std::to_string(i) + "); refused before parsing");
    } else if (c == '}' || c == ']') {
      --depth;
    }
  }
}

// Keys of the glTF 2.0 schema whose values are indices or counts (whole numbers).
const std::set<std::string>& indexKeys() {
  static const std::set<std::string> keys{"bufferView",
                                          "count",
                                          "componentType",
                                          "buffer",
                                          "byteStride",
                                          "indices",
                                          "material",
                                          "mode",
                                          "mesh",
                                          "skin",
                                          "camera",
                                          "skeleton",
                                          "inverseBindMatrices",
                                          "sampler",
                                          "node",
                                          "input",
                                          "output",
                                          "source",
                                          "scene",
                                          "texCoord",
                                          "index"};
  return keys;
}
const std::set<std::string>& byteKeys() {
  static const std::set<std::string> keys{"byteOffset", "byteLength"};
  return keys;
}
// Keys whose values are arrays (or objects) of indices.
const std::set<std::string>& indexListKeys() {
  static const std::set<std::string> keys{"children", "joints", "nodes", "attributes", "targets"};
  return keys;
}

void checkIndex(const std::string& file, const Json& value, const std::string& where, double limit) {
  if (!value.is_number()) return;  // tinygltf reports the type
  const bool whole = value.is_number_unsigned() || value.is_number_integer() ||
                     (value.is_number_float() && std::floor(value.get<double>()) == value.get<double>());
  const double x = value.get<double>();
  if (!whole || x < 0 || x > limit) {
    throw FileError(file, 0,
                    where + " is " + value.dump() + ", not a valid " +
                        (limit > 3e9 ? "byte count (a whole number from 0 to 2^53)"
                                     : "index or count (a whole number from 0 to 2147483647)"));
  }
}

void checkIndices(const std::string& file, const Json& node, const std::string& where) {
  constexpr double kIndexLimit = 2147483647.0, kByteLimit = 9007199254740992.0;
  if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) checkIndices(file, node[i], where + "[" + std::to_string(i) + "]");
    return;
  }
  if (!node.is_object()) return;
  for (const auto& [key, value] : node.items()) {
    if (key == "extras" || key == "extensions") continue;  // free-form
    const std::string at = where.empty() ? key : where + "." + key;
    if (indexKeys().count(key)) checkIndex(file, value, at, kIndexLimit);
    if (byteKeys().count(key)) checkIndex(file, value, at, kByteLimit);
    if (indexListKeys().count(key)) {
      auto checkList = [&](const Json& list, const std::string& listAt) {
        if (list.is_array())
          for (std::size_t i = 0; i < list.size(); ++i)
            checkIndex(file, list[i], listAt + "[" + std::to_string(i) + "]", kIndexLimit);
        else if (list.is_object())
          for (const auto& [name, index] : list.items()) checkIndex(file, index, listAt + "." + name, kIndexLimit);
      };
      if (key == "targets" && value.is_array()) {  // morph targets: an array of attribute -> accessor objects
        for (std::size_t i = 0; i < value.size(); ++i) checkList(value[i], at + "[" + std::to_string(i) + "]");
      } else if (key != "nodes" || value.is_array()) {
        checkList(value, at);
      }
    }
    if (value.is_object() || value.is_array()) checkIndices(file, value, at);
  }
}

// Required extensions that change no geometry the reader uses.
bool harmless(const std::string& extension) {
  for (const char* prefix : {"KHR_materials_", "KHR_texture_", "KHR_lights_punctual", "EXT_texture_"})
    if (extension.rfind(prefix, 0) == 0) return true;
  return false;
}

void checkDocument(const std::string& file, const char* text, std::size_t length) {
  checkDepth(file, text, length);
  Json document;
  try {
    document = Json::parse(text, text + length);
  } catch (const Json::exception& e) {
    throw FileError(file, 0, std::string("is not valid JSON: ") + e.what());
  }
  if (!document.is_object()) throw FileError(file, 0, "its JSON is not an object");
  const auto asset = document.find("asset");
  if (asset == document.end() || !asset->is_object()) throw FileError(file, 0, "has no 'asset' object");
  for (const char* key : {"version", "minVersion"}) {
    const auto version = asset->find(key);
    if (version == asset->end()) continue;
    if (!version->is_string()) throw FileError(file, 0, std::string("asset.") + key + " is not a string");
    const std::string v = version->get<std::string>();
    if (!v.empty() && v[0] == '1')
      throw FileError(file, 0, "is glTF 1.0 (asset." + std::string(key) + " " + v + ")" + kConvert);
    if (v.rfind("2.", 0) != 0)
      throw FileError(file, 0, "asset." + std::string(key) + " is '" + v + "'; only glTF 2.x is supported");
  }
  if (const auto required = document.find("extensionsRequired"); required != document.end() && required->is_array())
    for (const auto& extension : *required) {
      const std::string name = extension.is_string() ? extension.get<std::string>() : extension.dump();
      if (!harmless(name))
        throw FileError(file, 0,
                        "requires the extension " + name +
                            ", which this reader does not support (a loader must refuse a required extension it "
                            "cannot honour)");
    }
  // URIs are relative to the file or data: URIs (glTF 2.0, 2.8); an absolute path would name a file elsewhere
  // on this machine only, and tinygltf would look for it below the file's folder.
  for (const char* list : {"buffers", "images"}) {
    const auto items = document.find(list);
    if (items == document.end() || !items->is_array()) continue;
    for (std::size_t i = 0; i < items->size(); ++i) {
      const auto uri = (*items)[i].find("uri");
      if (uri == (*items)[i].end() || !uri->is_string()) continue;
      const std::string text = uri->get<std::string>();
      if (!text.empty() && (text[0] == '/' || text.rfind("file:", 0) == 0))
        throw FileError(file, 0,
                        std::string(list) + "[" + std::to_string(i) + "].uri is the absolute path '" + text +
                            "'; glTF URIs are relative to the file (or data: URIs), so the file would not travel: "
                            "give the path relative to the .gltf");
    }
  }
  checkIndices(file, document, "");
}

std::uint32_t little32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

bool readRegularFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
  std::uint64_t size = 0;
  if (const std::string why = notReadable(path, size); !why.empty()) {
    if (err) *err += "'" + path + "' " + why + "\n";
    return false;
  }
  if (!readBytes(path, size, *out)) {
    if (err) *err += "'" + path + "' could not be read in full\n";
    return false;
  }
  return true;
}

// tinygltf's own check opens the file, which blocks on a FIFO; stat does not.
bool fileExists(const std::string& path, void*) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace

CheckedFile preflight(const fs::path& path) {
  const std::string file = path.string();
  std::uint64_t size = 0;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FileError(file, 0, "no such file");
  if (const std::string why = notReadable(file, size); !why.empty())
    throw FileError(file, 0, why == "is a folder, not a file" ? "is a folder, not a glTF file" : why);
  if (size < 4) throw FileError(file, 0, "is too short to be a glTF file (" + std::to_string(size) + " bytes)");
  CheckedFile out;
  if (!readBytes(file, size, out.bytes)) throw FileError(file, 0, "could not be read in full");
  const unsigned char* b = out.bytes.data();
  out.binary = std::memcmp(b, "glTF", 4) == 0;
  if (!out.binary) {
    std::size_t start = size >= 3 && b[0] == 0xEF && b[1] == 0xBB && b[2] == 0xBF ? 3 : 0;  // a UTF-8 BOM
    checkDocument(file, reinterpret_cast<const char*>(b) + start, out.bytes.size() - start);
    return out;
  }
  if (size < 20) throw FileError(file, 0, "is a GLB file too short for its header and first chunk");
  const std::uint32_t version = little32(b + 4), length = little32(b + 8);
  if (version == 1) throw FileError(file, 0, "is glTF 1.0 (binary glTF version 1)" + kConvert);
  if (version != 2)
    throw FileError(file, 0, "is binary glTF version " + std::to_string(version) + "; only 2 is supported");
  if (length != size)
    throw FileError(
        file, 0, "its GLB header says " + std::to_string(length) + " bytes, but the file has " + std::to_string(size));
  const std::uint32_t jsonLength = little32(b + 12), jsonType = little32(b + 16);
  if (jsonType != 0x4E4F534Au) throw FileError(file, 0, "its first GLB chunk is not JSON");
  if (jsonLength > size - 20)
    throw FileError(file, 0,
                    "its JSON chunk of " + std::to_string(jsonLength) + " bytes runs past the end of the file");
  checkDocument(file, reinterpret_cast<const char*>(b + 20), jsonLength);
  return out;
}

tinygltf::FsCallbacks regularFileCallbacks() {
  tinygltf::FsCallbacks callbacks{};
  callbacks.FileExists = &fileExists;
  callbacks.ExpandFilePath = &tinygltf::ExpandFilePath;
  callbacks.ReadWholeFile = &readRegularFile;
  callbacks.WriteWholeFile = &tinygltf::WriteWholeFile;
  callbacks.user_data = nullptr;
  return callbacks;
}

}  // namespace skinning::plugins::gltf
