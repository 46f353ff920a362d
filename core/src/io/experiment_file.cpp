// The experiment file (skinning/experiment_file.h), read and written with
// nlohmann/json (Debian's nlohmann-json3-dev), which is compiled here only.
#include "skinning/experiment_file.h"

#include <algorithm>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "skinning/error.h"
#include "skinning/io/text_reader.h"
#include "skinning/method_text.h"

namespace skinning {

namespace {

// Read as nlohmann::json (an object's keys sorted: "parameters" given as an
// object come in name order), written as ordered_json (keys in schema order).
using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

// 1-based line of a byte offset.
int lineAt(const std::string& text, std::size_t byte) {
  return 1 + static_cast<int>(std::count(
                 text.begin(), text.begin() + static_cast<std::ptrdiff_t>(std::min(byte, text.size())), '\n'));
}

// The line of every key path of the text ("color.mode", "methods[1].solver";
// an array element "methods[1]" at its first character). A small scanner of
// the JSON structure (strings, comments, brackets), as nlohmann/json keeps no
// positions. Text that is not valid JSON is reported by the parser instead.
std::map<std::string, int> keyLines(const std::string& text) {
  struct Frame {
    bool array;
    int index;
    std::string path;
  };
  std::map<std::string, int> lines;
  std::vector<Frame> stack;
  bool expectingKey = false;
  std::string pendingKey;  // the path of the key whose value comes next
  int line = 1;
  auto elementPath = [&]() -> std::string {
    if (stack.empty()) return "";
    const Frame& top = stack.back();
    return top.array ? top.path + "[" + std::to_string(top.index) + "]" : pendingKey;
  };
  auto valueStarts = [&] {
    if (!stack.empty() && stack.back().array) lines.emplace(elementPath(), line);
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '\n') {
      ++line;
    } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;
    } else if (ch == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      for (i += 2; i + 1 < text.size() && !(text[i] == '*' && text[i + 1] == '/'); ++i)
        if (text[i] == '\n') ++line;
      ++i;
    } else if (ch == '"') {
      std::string s;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\' && i + 1 < text.size()) ++i;
        s += text[i];
      }
      if (expectingKey && !stack.empty() && !stack.back().array) {
        pendingKey = stack.back().path.empty() ? s : stack.back().path + "." + s;
        lines.emplace(pendingKey, line);
        expectingKey = false;
      } else {
        valueStarts();
      }
    } else if (ch == '{' || ch == '[') {
      valueStarts();
      stack.push_back({ch == '[', 0, elementPath()});
      expectingKey = ch == '{';
    } else if (ch == '}' || ch == ']') {
      if (!stack.empty()) stack.pop_back();
    } else if (ch == ',') {
      if (!stack.empty() && stack.back().array) ++stack.back().index;
      expectingKey = !stack.empty() && !stack.back().array;
    } else if (ch != ':' && ch != ' ' && ch != '\t' && ch != '\r') {
      valueStarts();  // a number, true, false or null
      while (i + 1 < text.size() && std::string(",]}\n \t\r/").find(text[i + 1]) == std::string::npos) ++i;
    }
  }
  return lines;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

// The file being read: its name, the lines of its keys, its folder.
struct Source {
  std::string name;
  std::map<std::string, int> lines;
  std::filesystem::path folder;

  // The line of a key path, or of its nearest enclosing key.
  int lineOf(std::string path) const {
    while (!path.empty()) {
      if (const auto it = lines.find(path); it != lines.end()) return it->second;
      const std::size_t cut = path.find_last_of(".[");
      path = cut == std::string::npos ? "" : path.substr(0, cut);
    }
    return 1;
  }
  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw Error(name + ":" + std::to_string(lineOf(path)) + ": \"" + path + "\": " + problem);
  }
  std::string resolve(const std::string& p) const {
    if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
    return (folder / p).lexically_normal().string();
  }
};

std::string scalarText(const Source& source, const std::string& path, const Json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    std::ostringstream s;
    s.precision(17);
    s << v.get<double>();
    return s.str();
  }
  source.fail(path, "a parameter value must be a number, a string or a boolean, not " + std::string(v.type_name()));
}

// A method: "name", "name(k=v)", "" (the default) or {"name": ..., "parameters": {...} | ["k=v", ...]}.
MethodChoice readMethod(const Source& source, const std::string& path, const Json& v) {
  if (v.is_string()) {
    const std::string text = v.get<std::string>();
    if (text.empty()) return {};
    try {
      return parseMethod(text);
    } catch (const Error& e) {
      source.fail(path, e.what());
    }
  }
  if (!v.is_object()) source.fail(path, "a method is a name or an object {\"name\": ..., \"parameters\": {...}}");
  MethodChoice m;
  for (const auto& [key, value] : v.items()) {
    const std::string at = path + "." + key;
    if (key == "name") {
      if (!value.is_string()) source.fail(at, "must be a string");
      m.name = value.get<std::string>();
    } else if (key == "parameters") {
      if (value.is_object()) {
        for (const auto& [k, x] : value.items()) m.parameters.push_back(k + "=" + scalarText(source, at + "." + k, x));
      } else if (value.is_array()) {
        for (const auto& item : value)
          if (!item.is_string() || item.get<std::string>().find('=') == std::string::npos)
            source.fail(at, "as a list must hold \"key=value\" strings");
          else
            m.parameters.push_back(item.get<std::string>());
      } else {
        source.fail(at, "must be an object {\"key\": value} or a list of \"key=value\" strings");
      }
    } else {
      source.fail(at, "unknown key (name, parameters)");
    }
  }
  return m;
}

// The schema (defined below, one line per key), declared for the readers and writers.
template <class V>
void visitFields(V& v, ExperimentColor& c);
template <class V>
void visitFields(V& v, ExperimentPose& p);
template <class V>
void visitFields(V& v, ExperimentCamera& c);
template <class V>
void visitFields(V& v, ExperimentDisplay& d);
template <class V>
void visitFields(V& v, ExperimentSlice& s);
template <class V>
void visitFields(V& v, ExperimentMetrics& m);
template <class V>
void visitFields(V& v, ExperimentClip& c);

OrderedJson methodJson(const MethodChoice& m) {
  if (m.parameters.empty()) return OrderedJson(m.name);
  return OrderedJson{{"name", m.name}, {"parameters", m.parameters}};
}

// Reads the keys of one JSON object: each visitFields line below calls one of
// these with its key; finish() then refuses the keys nobody asked for.
class FieldReader {
 public:
  FieldReader(const Source& source, const Json& object, std::string path)
      : source_(source), object_(object), path_(std::move(path)) {}

  void flag(const char* key, std::optional<bool>& out) {
    if (const Json* v = find(key)) {
      if (!v->is_boolean()) fail(key, "must be true or false");
      out = v->get<bool>();
    }
  }
  void number(const char* key, std::optional<double>& out, double lo, double hi) {
    if (const Json* v = find(key)) {
      if (!v->is_number()) fail(key, "must be a number");
      const double x = v->get<double>();
      if (!(x >= lo && x <= hi))
        fail(key, numberText(x) + " is outside [" + numberText(lo) + ", " + numberText(hi) + "]");
      out = x;
    }
  }
  void integer(const char* key, std::optional<int>& out, int lo, int hi) {
    if (const Json* v = find(key)) out = integerOf(key, *v, lo, hi);
  }
  void text(const char* key, std::optional<std::string>& out, const std::vector<std::string>& choices = {}) {
    if (const Json* v = find(key)) {
      if (!v->is_string()) fail(key, "must be a string");
      const std::string s = v->get<std::string>();
      if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end())
        fail(key, "is \"" + s + "\", not one of " + joined(choices));
      out = s;
    }
  }
  void filePath(const char* key, std::optional<std::string>& out) {
    text(key, out);
    if (out) out = source_.resolve(*out);
  }
  void strings(const char* key, std::optional<std::vector<std::string>>& out) {
    if (const Json* v = find(key)) {
      if (v->is_string()) {
        out = std::vector<std::string>{v->get<std::string>()};
        return;
      }
      if (!v->is_array()) fail(key, "must be a list of strings");
      out.emplace();
      for (const auto& item : *v) {
        if (!item.is_string()) fail(key, "must be a list of strings, found " + std::string(item.type_name()));
        out->push_back(item.get<std::string>());
      }
      if (out->empty()) fail(key, "is empty; name at least one, or leave the key out");
    }
  }
  // A list of integers, or `all` for the empty list.
  void integers(const char* key, std::optional<std::vector<int>>& out, int lo, int hi, const char* all) {
    if (const Json* v = find(key)) {
      out.emplace();
      if (v->is_string() && v->get<std::string>() == all) return;
      if (!v->is_array()) fail(key, std::string("must be \"") + all + "\" or a list of integers");
      for (const auto& item : *v) out->push_back(integerOf(key, item, lo, hi));
    }
  }
  void vector3(const char* key, std::optional<Eigen::Vector3d>& out) {
    if (const Json* v = find(key)) {
      if (!v->is_array() || v->size() != 3 || !(*v)[0].is_number() || !(*v)[1].is_number() || !(*v)[2].is_number())
        fail(key, "must be a list of 3 numbers");
      out = Eigen::Vector3d((*v)[0].get<double>(), (*v)[1].get<double>(), (*v)[2].get<double>());
    }
  }
  void vector2(const char* key, std::optional<Eigen::Vector2d>& out, double lo, double hi) {
    if (const Json* v = find(key)) {
      if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number())
        fail(key, "must be a list of 2 numbers");
      const Eigen::Vector2d x((*v)[0].get<double>(), (*v)[1].get<double>());
      if (!(x.minCoeff() >= lo && x.maxCoeff() <= hi))
        fail(key, "has a number outside [" + numberText(lo) + ", " + numberText(hi) + "]");
      out = x;
    }
  }
  // A nested object, read by its own visitFields.
  template <class Group>
  void group(const char* key, Group& out) {
    if (const Json* v = find(key)) {
      if (!v->is_object()) fail(key, "must be an object");
      FieldReader nested(source_, *v, at(key));
      visitFields(nested, out);
      nested.finish();
    }
  }
  // A list of objects at `key`, each read by read(FieldReader&, path) into one item.
  template <class Item, class Read>
  void objects(const char* key, std::optional<std::vector<Item>>& out, Read read) {
    if (const Json* v = find(key)) {
      if (!v->is_array()) fail(key, "must be a list of objects");
      out.emplace();
      for (std::size_t i = 0; i < v->size(); ++i) {
        const std::string path = at(key) + "[" + std::to_string(i) + "]";
        if (!(*v)[i].is_object()) source_.fail(path, "must be an object");
        FieldReader item(source_, (*v)[i], path);
        out->push_back(read(item, path));
        item.finish();
      }
    }
  }
  void boneRotations(const char* key, std::optional<std::vector<ExperimentBoneRotation>>& out) {
    objects(key, out, [](FieldReader& b, const std::string&) {
      std::optional<int> bone;
      std::optional<double> twist, bend, side;
      b.integer("bone", bone, 0, 1 << 20);
      b.number("twist", twist, -360, 360);
      b.number("bend", bend, -360, 360);
      b.number("side", side, -360, 360);
      return ExperimentBoneRotation{bone.value_or(0), {twist.value_or(0), bend.value_or(0), side.value_or(0)}};
    });
  }
  // "clip.keys": [{"time": T, "bones": [...], "root": [x, y, z]}, ...].
  void keys(const char* key, std::optional<std::vector<ExperimentKey>>& out) {
    objects(key, out, [this](FieldReader& k, const std::string& path) {
      std::optional<double> time;
      std::optional<std::vector<ExperimentBoneRotation>> bones;
      std::optional<Eigen::Vector3d> root;
      k.number("time", time, -1e6, 1e6);
      k.boneRotations("bones", bones);
      k.vector3("root", root);
      if (!time) source_.fail(path, "a key needs its \"time\"");
      return ExperimentKey{*time, bones.value_or(std::vector<ExperimentBoneRotation>{}), root};
    });
  }
  void characters(std::vector<std::string>& out) {
    std::optional<std::vector<std::string>> list;
    strings("characters", list);
    std::optional<std::string> single;
    text("character", single);
    if (list && single) fail("character", "give \"characters\" or \"character\", not both");
    if (single) list = std::vector<std::string>{*single};
    if (!list) return;
    out.clear();
    for (const auto& c : *list) out.push_back(source_.resolve(c));
  }
  void methods(ExperimentFile& e) {
    if (const Json* v = find("handles")) e.defaults.handles = readMethod(source_, at("handles"), *v);
    if (const Json* v = find("solver")) e.defaults.solver = readMethod(source_, at("solver"), *v);
    const Json* deformers = find("deformers");
    const char* listKey = object_.contains("methods") ? "methods" : "views";
    const Json* list = find(listKey);
    if (object_.contains("methods") && object_.contains("views"))
      fail("views", "give \"methods\" or \"views\", not both");
    if (deformers && list) fail("deformers", std::string("give \"deformers\" or \"") + listKey + "\", not both");
    if (deformers) {
      std::vector<MethodChoice> choices;
      if (deformers->is_string()) {
        try {
          choices = parseMethodList(deformers->get<std::string>());
        } catch (const Error& error) {
          fail("deformers", error.what());
        }
      } else if (deformers->is_array()) {
        for (std::size_t i = 0; i < deformers->size(); ++i)
          choices.push_back(readMethod(source_, at("deformers") + "[" + std::to_string(i) + "]", (*deformers)[i]));
      } else {
        fail("deformers", "must be a list of methods");
      }
      if (choices.empty()) fail("deformers", "is empty; name at least one deformer, or leave the key out");
      e.methods = methodsForDeformers(e.defaults, choices);
    }
    if (list) {
      if (!list->is_array() || list->empty())
        fail(listKey, "must be a list of at least one {\"handles\", \"solver\", \"deformer\"}");
      e.methods.clear();
      for (std::size_t i = 0; i < list->size(); ++i) {
        const std::string path = at(listKey) + "[" + std::to_string(i) + "]";
        const Json& item = (*list)[i];
        if (!item.is_object()) source_.fail(path, "must be an object {\"handles\", \"solver\", \"deformer\"}");
        MethodSet m = i == 0 ? e.defaults : e.methods.front();
        for (const auto& [key, value] : item.items()) {
          MethodChoice* step = key == "handles"    ? &m.handles
                               : key == "solver"   ? &m.solver
                               : key == "deformer" ? &m.deformer
                                                   : nullptr;
          if (!step) source_.fail(path + "." + key, "unknown key (handles, solver, deformer)");
          *step = readMethod(source_, path + "." + key, value);
        }
        e.methods.push_back(m);
      }
    }
  }

  // Fails on the first key no field asked for (a misspelt key must not
  // silently leave its setting at the default).
  void finish() const {
    for (const auto& [key, ignored] : object_.items())
      if (std::find(known_.begin(), known_.end(), key) == known_.end())
        fail(key.c_str(), "unknown key (" + joined(known_) + ")");
  }

 private:
  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void fail(const char* key, const std::string& problem) const { source_.fail(at(key), problem); }
  const Json* find(const char* key) {
    known_.push_back(key);
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  int integerOf(const char* key, const Json& v, int lo, int hi) const {
    if (!v.is_number_integer() &&
        !(v.is_number_float() && v.get<double>() == static_cast<double>(static_cast<long long>(v.get<double>()))))
      fail(key, "must be an integer, not " + std::string(v.type_name()));
    const long long n = v.is_number_integer() ? v.get<long long>() : static_cast<long long>(v.get<double>());
    if (n < lo || n > hi)
      fail(key, std::to_string(n) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return static_cast<int>(n);
  }
  static std::string numberText(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }

  const Source& source_;
  const Json& object_;
  std::string path_;
  std::vector<std::string> known_;
};

// Writes the keys that are set, in visitFields order.
class FieldWriter {
 public:
  explicit FieldWriter(OrderedJson& object) : object_(object) {}

  template <class T>
  void put(const char* key, const std::optional<T>& v) {
    if (v) object_[key] = *v;
  }
  void flag(const char* key, const std::optional<bool>& v) { put(key, v); }
  void number(const char* key, const std::optional<double>& v, double, double) { put(key, v); }
  void integer(const char* key, const std::optional<int>& v, int, int) { put(key, v); }
  void text(const char* key, const std::optional<std::string>& v, const std::vector<std::string>& = {}) { put(key, v); }
  void filePath(const char* key, const std::optional<std::string>& v) { put(key, v); }
  void strings(const char* key, const std::optional<std::vector<std::string>>& v) { put(key, v); }
  void integers(const char* key, const std::optional<std::vector<int>>& v, int, int, const char* all) {
    if (v) object_[key] = v->empty() ? OrderedJson(all) : OrderedJson(*v);
  }
  void vector3(const char* key, const std::optional<Eigen::Vector3d>& v) {
    if (v) object_[key] = {v->x(), v->y(), v->z()};
  }
  void vector2(const char* key, const std::optional<Eigen::Vector2d>& v, double, double) {
    if (v) object_[key] = {v->x(), v->y()};
  }
  template <class Group>
  void group(const char* key, Group& g) {
    OrderedJson nested = OrderedJson::object();
    FieldWriter writer(nested);
    visitFields(writer, g);
    if (!nested.empty()) object_[key] = nested;
  }
  void boneRotations(const char* key, const std::optional<std::vector<ExperimentBoneRotation>>& v) {
    if (!v) return;
    OrderedJson list = OrderedJson::array();
    for (const auto& b : *v)
      list.push_back(
          {{"bone", b.bone}, {"twist", b.rotation.twist}, {"bend", b.rotation.bend}, {"side", b.rotation.side}});
    object_[key] = list;
  }
  void keys(const char* key, const std::optional<std::vector<ExperimentKey>>& v) {
    if (!v) return;
    OrderedJson list = OrderedJson::array();
    for (const ExperimentKey& k : *v) {
      OrderedJson item = OrderedJson::object();
      FieldWriter w(item);
      w.number("time", k.time, 0, 0);
      w.boneRotations("bones", k.bones);
      w.vector3("root", k.root);
      list.push_back(item);
    }
    object_[key] = list;
  }
  void characters(const std::vector<std::string>& c) {
    if (!c.empty()) object_["characters"] = c;
  }
  // The top-level handles and solver when named, then every method in full
  // but for what the reader fills in (an entry's step equal to the first
  // entry's, the first entry's equal to the top level's).
  void methods(const ExperimentFile& e) {
    if (!e.defaults.handles.name.empty()) object_["handles"] = methodJson(e.defaults.handles);
    if (!e.defaults.solver.name.empty()) object_["solver"] = methodJson(e.defaults.solver);
    if (e.methods.empty()) return;
    OrderedJson list = OrderedJson::array();
    for (std::size_t i = 0; i < e.methods.size(); ++i) {
      const MethodSet& m = e.methods[i];
      const MethodSet& inherited = i == 0 ? e.defaults : e.methods.front();
      OrderedJson item = OrderedJson::object();
      auto step = [&](const char* key, const MethodChoice& c, const MethodChoice& from) {
        if (c.name != from.name || c.parameters != from.parameters) item[key] = methodJson(c);
      };
      step("handles", m.handles, inherited.handles);
      step("solver", m.solver, inherited.solver);
      step("deformer", m.deformer, inherited.deformer);
      list.push_back(item);
    }
    object_["methods"] = list;
  }

 private:
  OrderedJson& object_;
};

// ---- the schema: one line per key ------------------------------------------

const std::vector<std::string> kPoseSources = {"animation", "rest", "example", "stress", "clip"};
const std::vector<std::string> kGizmoChoices = {"auto", "on", "off"};
const std::vector<std::string> kReferences = {"view 1", "truth"};
const std::vector<std::string> kSkeletonStyles = {"auto", "thin", "full", "translucent"};
const std::vector<std::string> kViewSkeletonStyles = {"default", "full", "thin", "translucent", "none"};
const std::vector<std::string> kBoneLabels = {"auto", "on", "off"};

template <class V>
void visitFields(V& v, ExperimentColor& c) {
  v.text("mode", c.mode);
  v.integer("bone", c.bone, 0, 1 << 20);
  v.text("reference", c.reference, kReferences);
  v.flag("fixed_range", c.fixedRange);
  v.number("lo", c.lo, -1e300, 1e300);
  v.number("hi", c.hi, -1e300, 1e300);
  v.strings("references", c.references);
  v.integer("checker_scale", c.checkerScale, 1, 1024);
}

template <class V>
void visitFields(V& v, ExperimentPose& p) {
  v.text("source", p.source, kPoseSources);
  v.integer("example", p.example, 0, 1 << 20);
  v.number("time", p.time, 0, 1e6);
  v.number("duration", p.duration, 0, 1e6);
  v.filePath("pose_file", p.poseFile);
  v.boneRotations("bones", p.bones);
}

template <class V>
void visitFields(V& v, ExperimentCamera& c) {
  v.vector3("center", c.center);
  v.number("distance", c.distance, 1e-12, 1e300);
  v.number("yaw", c.yaw, -1e6, 1e6);
  v.number("pitch", c.pitch, -89, 89);
  v.flag("orthographic", c.orthographic);
  v.number("zoom", c.zoom, 1e-3, 1e3);
}

template <class V>
void visitFields(V& v, ExperimentDisplay& d) {
  v.flag("skeleton", d.skeleton);
  v.flag("mesh", d.mesh);
  v.flag("wireframe", d.wireframe);
  v.flag("flat", d.flat);
  v.flag("skeleton_on_top", d.skeletonOnTop);
  v.text("skeleton_style", d.skeletonStyle, kSkeletonStyles);
  v.text("bone_labels", d.boneLabels, kBoneLabels);
  v.strings("view_skeletons", d.viewSkeletons);
  v.text("gizmo", d.gizmo, kGizmoChoices);
}

template <class V>
void visitFields(V& v, ExperimentSlice& s) {
  v.flag("on", s.on);
  v.number("at", s.at, 0, 1);
  v.vector2("tilt", s.tilt, -89, 89);
}

template <class V>
void visitFields(V& v, ExperimentMetrics& m) {
  v.strings("shown", m.shown);  // the names are checked by the viewer (app/gui/experiment.cpp)
  v.integer("samples", m.samples, 0, 10000);
}

template <class V>
void visitFields(V& v, ExperimentClip& c) {
  v.keys("keys", c.keys);
}

template <class V>
void visitFields(V& v, ExperimentEvaluation& e) {
  v.strings("poses", e.poses);
  v.integers("stress_bones", e.stressBones, 0, 1 << 20, "all");
  v.integer("stress_steps", e.stressSteps, 2, 181);
  v.integer("workers", e.workers, 0, 1024);
  v.flag("self_intersections", e.selfIntersections);
}

// The top level ("version" is read and written before these).
template <class V>
void visitFields(V& v, ExperimentFile& e) {
  v.characters(e.characters);  // "characters" or "character"
  v.text("animation", e.animation);
  v.methods(e);                  // "handles", "solver", "methods" (or "views", or "deformers")
  visitFields(v, e.evaluation);  // the evaluation's keys, at the top level
  v.group("color", e.color);
  v.flag("overlay", e.overlay);
  v.group("pose", e.pose);
  v.filePath("truth", e.truth);
  v.filePath("truth_sequence", e.truthSequence);
  v.filePath("obj", e.obj);
  v.group("camera", e.camera);
  v.group("display", e.display);
  v.group("slice", e.slice);
  v.group("metrics", e.metrics);
  v.group("clip", e.clip);
}

}  // namespace

std::vector<MethodSet> methodsForDeformers(const MethodSet& base, const std::vector<MethodChoice>& deformers) {
  std::vector<MethodSet> methods;
  for (const MethodChoice& d : deformers) methods.push_back({base.handles, base.solver, d});
  return methods;
}

ExperimentFile parseExperimentFile(const std::string& text, const std::string& name,
                                   const std::filesystem::path& folder) {
  Json root;
  try {
    root = Json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const Json::out_of_range& e) {
    // e.g. "[json.exception.out_of_range.406] number overflow parsing '1e400'": find the number's line.
    const std::string what = e.what();
    const auto quote = what.find('\'');
    const std::string number = quote == std::string::npos ? "" : what.substr(quote + 1, what.rfind('\'') - quote - 1);
    const auto at = number.empty() ? std::string::npos : text.find(number);
    throw Error(name + ":" + std::to_string(at == std::string::npos ? 1 : lineAt(text, at)) + ": the number " +
                (number.empty() ? std::string("here") : number) + " does not fit a double");
  } catch (const Json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line L, column C: ..."; keep the problem.
    const std::string what = e.what();
    const auto colon = what.find(": ", what.find("column"));
    throw Error(name + ":" + std::to_string(lineAt(text, e.byte == 0 ? 0 : e.byte - 1)) + ": JSON syntax error" +
                (colon == std::string::npos ? "" : ": " + what.substr(colon + 2)));
  }
  if (!root.is_object()) throw Error(name + ":1: an experiment file is a JSON object {\"characters\": [...], ...}");
  const Source source{name, keyLines(text), folder};
  ExperimentFile e;
  FieldReader reader(source, root, "");
  std::optional<int> version;
  reader.integer("version", version, 1, kExperimentFileVersion);
  e.version = version.value_or(kExperimentFileVersion);
  visitFields(reader, e);
  reader.finish();
  return e;
}

ExperimentFile readExperimentFile(const std::filesystem::path& file) {
  std::string text = io::readInputFile(file, file.string());
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte order mark
  return parseExperimentFile(text, file.string(), file.parent_path());
}

std::string experimentFileJson(const ExperimentFile& experiment) {
  OrderedJson root = OrderedJson::object();
  root["version"] = kExperimentFileVersion;
  ExperimentFile copy = experiment;  // visitFields takes the fields by reference
  FieldWriter writer(root);
  visitFields(writer, copy);
  return root.dump(2) + "\n";
}

}  // namespace skinning
