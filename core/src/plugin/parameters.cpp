#include "skinning/plugin/parameters.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

#include "skinning/error.h"
#include "skinning/io/number_parsing.h"

namespace skinning {

const char* toString(ParameterType type) {
  switch (type) {
    case ParameterType::Number:
      return "number";
    case ParameterType::Integer:
      return "integer";
    case ParameterType::Bool:
      return "bool";
    case ParameterType::Choice:
      return "choice";
    case ParameterType::FilePath:
      return "path";
  }
  return "?";
}

ParameterSpec ParameterSpec::number(std::string name, double value, double min, double max, std::string help) {
  return {std::move(name), ParameterType::Number, value, min, max, {}, std::move(help)};
}
ParameterSpec ParameterSpec::integer(std::string name, long long value, long long min, long long max,
                                     std::string help) {
  return {std::move(name), ParameterType::Integer, value, double(min), double(max), {}, std::move(help)};
}
ParameterSpec ParameterSpec::flag(std::string name, bool value, std::string help) {
  return {std::move(name), ParameterType::Bool, value, 0, 1, {}, std::move(help)};
}
ParameterSpec ParameterSpec::choice(std::string name, std::string value, std::vector<std::string> choices,
                                    std::string help) {
  return {std::move(name), ParameterType::Choice, std::move(value), 0, 0, std::move(choices), std::move(help)};
}
ParameterSpec ParameterSpec::filePath(std::string name, std::string value, std::string help) {
  return {std::move(name), ParameterType::FilePath, std::move(value), 0, 0, {}, std::move(help)};
}

ParameterSet::ParameterSet(std::vector<ParameterSpec> specs) : specs_(std::move(specs)) {
  for (const auto& s : specs_) values_.push_back(s.defaultValue);
}

std::size_t ParameterSet::indexOf(const std::string& name) const {
  for (std::size_t i = 0; i < specs_.size(); ++i)
    if (specs_[i].name == name) return i;
  std::string known;
  for (const auto& s : specs_) known += (known.empty() ? "" : ", ") + s.name;
  throw Error("unknown parameter '" + name + "'" +
              (known.empty() ? " (this plugin has none)" : " (known: " + known + ")"));
}

const ParameterSpec& ParameterSet::spec(const std::string& name) const { return specs_[indexOf(name)]; }

void ParameterSet::set(const std::string& name, const ParameterValue& value) {
  const std::size_t i = indexOf(name);
  const ParameterSpec& s = specs_[i];
  auto outOfRange = [&](double v) {
    if (v < s.minimum || v > s.maximum) {
      std::ostringstream m;
      m << "parameter '" << name << "': " << v << " is outside [" << s.minimum << ", " << s.maximum << "]";
      throw Error(m.str());
    }
  };
  switch (s.type) {
    case ParameterType::Number: {
      double v;
      if (auto* d = std::get_if<double>(&value))
        v = *d;
      else if (auto* n = std::get_if<long long>(&value))
        v = double(*n);
      else
        throw Error("parameter '" + name + "' is a number");
      if (!std::isfinite(v)) throw Error("parameter '" + name + "' must be finite");
      outOfRange(v);
      values_[i] = v;
      break;
    }
    case ParameterType::Integer: {
      auto* n = std::get_if<long long>(&value);
      if (!n) throw Error("parameter '" + name + "' is an integer");
      outOfRange(double(*n));
      values_[i] = *n;
      break;
    }
    case ParameterType::Bool:
      if (!std::holds_alternative<bool>(value)) throw Error("parameter '" + name + "' is true or false");
      values_[i] = value;
      break;
    case ParameterType::Choice: {
      auto* t = std::get_if<std::string>(&value);
      if (!t || std::find(s.choices.begin(), s.choices.end(), *t) == s.choices.end()) {
        std::string options;
        for (const auto& c : s.choices) options += (options.empty() ? "" : ", ") + c;
        throw Error("parameter '" + name + "' must be one of: " + options);
      }
      values_[i] = *t;
      break;
    }
    case ParameterType::FilePath:
      if (!std::holds_alternative<std::string>(value)) throw Error("parameter '" + name + "' is a path");
      values_[i] = value;
      break;
  }
}

void ParameterSet::set(const std::string& name, const std::string& text) {
  const ParameterSpec& s = spec(name);
  auto bad = [&](const char* what) { throw Error("parameter '" + name + "': '" + text + "' is not " + what); };
  switch (s.type) {
    // The same number rules as the file readers and the command line.
    case ParameterType::Number: {
      double v = 0;
      const io::NumberStatus status = io::parseDouble(text, v);
      if (status != io::NumberStatus::Ok) throw Error("parameter '" + name + "': " + io::describe(status, text, false));
      set(name, ParameterValue(v));
      break;
    }
    case ParameterType::Integer: {
      long long v = 0;
      const io::NumberStatus status = io::parseInteger(text, v);
      if (status != io::NumberStatus::Ok) throw Error("parameter '" + name + "': " + io::describe(status, text, true));
      set(name, ParameterValue(v));
      break;
    }
    case ParameterType::Bool:
      if (text == "true" || text == "1" || text == "on" || text == "yes")
        set(name, ParameterValue(true));
      else if (text == "false" || text == "0" || text == "off" || text == "no")
        set(name, ParameterValue(false));
      else
        bad("true or false");
      break;
    case ParameterType::Choice:
    case ParameterType::FilePath:
      set(name, ParameterValue(text));
      break;
  }
}

void ParameterSet::assign(const std::string& keyEqualsValue) {
  const auto eq = keyEqualsValue.find('=');
  if (eq == std::string::npos || eq == 0) throw Error("parameter '" + keyEqualsValue + "' must be written key=value");
  set(keyEqualsValue.substr(0, eq), keyEqualsValue.substr(eq + 1));
}

double ParameterSet::number(const std::string& name) const { return std::get<double>(values_[indexOf(name)]); }
long long ParameterSet::integer(const std::string& name) const { return std::get<long long>(values_[indexOf(name)]); }
bool ParameterSet::flag(const std::string& name) const { return std::get<bool>(values_[indexOf(name)]); }
const std::string& ParameterSet::text(const std::string& name) const {
  return std::get<std::string>(values_[indexOf(name)]);
}

std::string ParameterSet::toText(const std::string& name) const {
  const ParameterValue& v = values_[indexOf(name)];
  if (auto* d = std::get_if<double>(&v)) {
    std::ostringstream s;
    s << *d;
    return s.str();
  }
  if (auto* n = std::get_if<long long>(&v)) return std::to_string(*n);
  if (auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return std::get<std::string>(v);
}

}  // namespace skinning
