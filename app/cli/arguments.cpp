#include "arguments.h"

#include <algorithm>
#include <charconv>

#include "skinning/error.h"

namespace skinning::cli {

Arguments::Arguments(int argc, char** argv, int first, const std::vector<std::string>& valueOptions,
                     const std::vector<std::string>& flags) {
  auto listed = [](const std::vector<std::string>& list, const std::string& name) {
    return std::find(list.begin(), list.end(), name) != list.end();
  };
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
    } else if (arg.rfind("--", 0) == 0) {
      const std::string name = arg.substr(2);
      if (listed(valueOptions, name)) {
        if (i + 1 >= argc) throw Error("option " + arg + " needs a value");
        values_[name].push_back(argv[++i]);
      } else if (listed(flags, name)) {
        values_[name].push_back("true");
      } else {
        std::string accepted;
        for (const auto& o : valueOptions) accepted += " --" + o;
        for (const auto& o : flags) accepted += " --" + o;
        throw Error("unknown option " + arg + " (accepted:" + (accepted.empty() ? " none" : accepted) + ")");
      }
    } else {
      positional_.push_back(arg);
    }
  }
}

std::optional<std::string> Arguments::value(const std::string& option) const {
  auto it = values_.find(option);
  if (it == values_.end()) return std::nullopt;
  return it->second.back();
}

std::string Arguments::value(const std::string& option, const std::string& fallback) const {
  return value(option).value_or(fallback);
}

double Arguments::number(const std::string& option, double fallback) const {
  auto v = value(option);
  if (!v) return fallback;
  double x = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || p != v->data() + v->size()) throw Error("--" + option + ": '" + *v + "' is not a number");
  return x;
}

long long Arguments::integer(const std::string& option, long long fallback) const {
  auto v = value(option);
  if (!v) return fallback;
  long long x = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (ec != std::errc() || p != v->data() + v->size()) throw Error("--" + option + ": '" + *v + "' is not an integer");
  return x;
}

std::vector<std::string> Arguments::all(const std::string& option) const {
  auto it = values_.find(option);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Arguments::required(const std::string& option) const {
  auto v = value(option);
  if (!v) throw Error("missing required option --" + option);
  return *v;
}

}  // namespace skinning::cli
