#include "arguments.h"

#include <algorithm>

#include "skinning/error.h"
#include "skinning/io/number_parsing.h"

namespace skinning::cli {

Arguments::Arguments(int argc, char** argv, int first, const std::vector<std::string>& valueOptions,
                     const std::vector<std::string>& flags)
    : commandLine_("skinning") {
  for (int i = 1; i < argc; ++i) commandLine_ += std::string(" ") + argv[i];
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

// Numbers follow the file readers' rules (io/number_parsing.h): "+1" is a number,
// "inf" and "nan" are not, and a value too large says so.
double Arguments::number(const std::string& option, double fallback) const {
  auto v = value(option);
  if (!v) return fallback;
  double x = 0;
  const io::NumberStatus status = io::parseDouble(*v, x);
  if (status != io::NumberStatus::Ok) throw Error("--" + option + ": " + io::describe(status, *v, false));
  return x;
}

long long Arguments::integer(const std::string& option, long long fallback) const {
  auto v = value(option);
  if (!v) return fallback;
  long long x = 0;
  const io::NumberStatus status = io::parseInteger(*v, x);
  if (status != io::NumberStatus::Ok) throw Error("--" + option + ": " + io::describe(status, *v, true));
  return x;
}

long long Arguments::integer(const std::string& option, long long fallback, long long minimum,
                             long long maximum) const {
  const long long x = integer(option, fallback);
  if (x < minimum || x > maximum)
    throw Error("--" + option + ": " + std::to_string(x) + " is outside [" + std::to_string(minimum) + ", " +
                std::to_string(maximum) + "]");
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
