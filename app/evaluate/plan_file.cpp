// The experiment file of `skinning evaluate --config` (plan_file.h), read with
// nlohmann/json (Debian's nlohmann-json3-dev), which is compiled here only.
#include "plan_file.h"

#include "skinning/io/text_reader.h"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "skinning/error.h"

namespace skinning::evaluation {

namespace {

using nlohmann::json;

// 1-based line of a byte offset.
int lineAt(const std::string& text, std::size_t byte) {
  int line = 1;
  for (std::size_t i = 0; i < std::min(byte, text.size()); ++i)
    if (text[i] == '\n') ++line;
  return line;
}

// The line where a top-level key is written (its first occurrence as "key").
int lineOfKey(const std::string& text, const std::string& key) {
  const std::size_t at = text.find('"' + key + '"');
  return at == std::string::npos ? 1 : lineAt(text, at);
}

struct Reader {
  const std::string& text;
  const std::string& name;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw Error(name + ":" + std::to_string(lineOfKey(text, key)) + ": \"" + key + "\": " + problem);
  }

  std::string scalarText(const std::string& key, const json& v) const {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_number_integer()) return std::to_string(v.get<long long>());
    if (v.is_number()) {
      std::ostringstream s;
      s.precision(17);
      s << v.get<double>();
      return s.str();
    }
    fail(key, "a parameter value must be a number, a string or a boolean, not " + std::string(v.type_name()));
  }

  std::vector<std::string> parameters(const std::string& key, const json& v) const {
    std::vector<std::string> out;
    if (v.is_object()) {
      for (const auto& [k, value] : v.items()) out.push_back(k + "=" + scalarText(key, value));
    } else if (v.is_array()) {
      for (const auto& item : v) {
        if (!item.is_string() || item.get<std::string>().find('=') == std::string::npos)
          fail(key, "parameters as a list must be \"key=value\" strings");
        out.push_back(item.get<std::string>());
      }
    } else {
      fail(key, "\"parameters\" must be an object {\"key\": value} or a list of \"key=value\" strings");
    }
    return out;
  }

  MethodChoice method(const std::string& key, const json& v) const {
    if (v.is_string()) {
      const auto list = parseMethodList(v.get<std::string>());
      if (list.size() != 1) fail(key, "expected one method, got '" + v.get<std::string>() + "'");
      return list.front();
    }
    if (!v.is_object() || !v.contains("name") || !v["name"].is_string())
      fail(key, "a method is a name or an object {\"name\": ..., \"parameters\": {...}}");
    for (const auto& [k, ignored] : v.items())
      if (k != "name" && k != "parameters") fail(key, "unknown key \"" + k + "\" in a method (name, parameters)");
    MethodChoice m{v["name"].get<std::string>(), {}};
    if (m.name.empty()) fail(key, "empty method name");
    if (v.contains("parameters")) m.parameters = parameters(key, v["parameters"]);
    return m;
  }

  std::vector<std::string> strings(const std::string& key, const json& v) const {
    if (v.is_string()) return {v.get<std::string>()};
    if (!v.is_array()) fail(key, "expected a list of strings");
    std::vector<std::string> out;
    for (const auto& item : v) {
      if (!item.is_string()) fail(key, "expected a list of strings, found " + std::string(item.type_name()));
      out.push_back(item.get<std::string>());
    }
    return out;
  }

  long long integer(const std::string& key, const json& v, long long minimum, long long maximum) const {
    if (!v.is_number_integer()) fail(key, "expected an integer, not " + std::string(v.type_name()));
    const long long n = v.get<long long>();
    if (n < minimum || n > maximum)
      fail(key, std::to_string(n) + " is outside " + std::to_string(minimum) + ".." + std::to_string(maximum));
    return n;
  }
};

}  // namespace

Plan parsePlan(const std::string& text, const std::string& name, const std::filesystem::path& folder) {
  json root;
  try {
    root = json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const json::out_of_range& e) {
    // e.g. "[json.exception.out_of_range.406] number overflow parsing '1e400'": find the number's line.
    std::string what = e.what();
    const auto quote = what.find('\'');
    const std::string number = quote == std::string::npos ? "" : what.substr(quote + 1, what.rfind('\'') - quote - 1);
    const auto at = number.empty() ? std::string::npos : text.find(number);
    throw Error(name + ":" + std::to_string(at == std::string::npos ? 1 : lineAt(text, at)) + ": the number " +
                (number.empty() ? std::string("here") : number) + " does not fit a double");
  } catch (const json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line L, column C: ..."; keep the problem.
    std::string what = e.what();
    const auto colon = what.find(": ", what.find("column"));
    throw Error(name + ":" + std::to_string(lineAt(text, e.byte == 0 ? 0 : e.byte - 1)) + ": JSON syntax error" +
                (colon == std::string::npos ? "" : ": " + what.substr(colon + 2)));
  }
  const Reader r{text, name};
  if (!root.is_object()) throw Error(name + ":1: an experiment file is a JSON object {\"characters\": [...], ...}");
  Plan plan;
  for (const auto& [key, v] : root.items()) {
    if (key == "characters") {
      plan.characters.clear();
      for (const auto& c : r.strings(key, v)) {
        const std::filesystem::path p(c);
        plan.characters.push_back(p.is_absolute() ? c : (folder / p).lexically_normal().string());
      }
    } else if (key == "handles") {
      plan.handles = r.method(key, v);
    } else if (key == "solver") {
      plan.solver = r.method(key, v);
    } else if (key == "deformers") {
      plan.deformers.clear();
      if (v.is_string()) {
        plan.deformers = parseMethodList(v.get<std::string>());
      } else {
        if (!v.is_array()) r.fail(key, "expected a list of methods");
        for (const auto& item : v) plan.deformers.push_back(r.method(key, item));
      }
      if (plan.deformers.empty()) r.fail(key, "is empty; name at least one deformer, or leave the key out");
    } else if (key == "poses") {
      plan.poseSets = r.strings(key, v);
      if (plan.poseSets.empty()) r.fail(key, "is empty; name at least one pose set, or leave the key out");
    } else if (key == "stress_bones") {
      plan.stressBones.clear();
      if (v.is_string() && v.get<std::string>() == "all") continue;
      if (!v.is_array()) r.fail(key, "expected \"all\" or a list of bone numbers");
      for (const auto& b : v) plan.stressBones.push_back(static_cast<int>(r.integer(key, b, 0, 1 << 20)));
    } else if (key == "stress_steps") {
      plan.stressSteps = static_cast<int>(r.integer(key, v, 2, 181));
    } else if (key == "workers") {
      plan.workers = static_cast<int>(r.integer(key, v, 0, 1024));
    } else if (key == "self_intersections") {
      if (!v.is_boolean()) r.fail(key, "expected true or false");
      plan.selfIntersections = v.get<bool>();
    } else {
      r.fail(key,
             "unknown key (characters, handles, solver, deformers, poses, stress_bones, stress_steps, workers, "
             "self_intersections)");
    }
  }
  return plan;
}

std::string planToJson(const Plan& plan) {
  auto method = [](const MethodChoice& m) {
    if (m.parameters.empty()) return json(m.name);
    return json{{"name", m.name}, {"parameters", m.parameters}};
  };
  json root = json::object();
  // Absolute paths: the file is read relative to its own folder.
  json characters = json::array();
  for (const auto& c : plan.characters) characters.push_back(std::filesystem::absolute(c).lexically_normal().string());
  root["characters"] = characters;
  if (!plan.handles.name.empty()) root["handles"] = method(plan.handles);
  root["solver"] = method(plan.solver);
  json deformers = json::array();
  for (const auto& d : plan.deformers) deformers.push_back(method(d));
  root["deformers"] = deformers;
  root["poses"] = plan.poseSets;
  root["stress_bones"] = plan.stressBones.empty() ? json("all") : json(plan.stressBones);
  root["stress_steps"] = plan.stressSteps;
  root["workers"] = plan.workers;
  root["self_intersections"] = plan.selfIntersections;
  return root.dump(2) + "\n";
}

Plan readPlanFile(const std::filesystem::path& file) {
  std::string s = io::readInputFile(file, file.string());
  if (s.rfind("\xEF\xBB\xBF", 0) == 0) s.erase(0, 3);  // a UTF-8 byte order mark
  return parsePlan(s, file.string(), file.parent_path());
}

}  // namespace skinning::evaluation
