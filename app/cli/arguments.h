#pragma once
// Minimal command-line parsing for the `skinning` tool: positional arguments and
// `--name value` options (repeatable ones such as --param collect every value).
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace skinning::cli {

class Arguments {
 public:
  // valueOptions: options that take a value; flags: options that don't. Anything
  // else starting with "--" is an error that lists the accepted options.
  Arguments(int argc, char** argv, int first, const std::vector<std::string>& valueOptions,
            const std::vector<std::string>& flags);

  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& option) const { return values_.count(option) > 0; }
  bool helpRequested() const { return help_; }
  std::optional<std::string> value(const std::string& option) const;
  std::string value(const std::string& option, const std::string& fallback) const;
  // Values of numeric options; throw Error naming the option for text that is not
  // a finite number (or an integer), and for one that is too large.
  double number(const std::string& option, double fallback) const;
  long long integer(const std::string& option, long long fallback) const;
  // Same, and throws Error unless minimum <= value <= maximum.
  long long integer(const std::string& option, long long fallback, long long minimum, long long maximum) const;
  std::vector<std::string> all(const std::string& option) const;
  // Throws Error if the option is missing.
  std::string required(const std::string& option) const;
  // The whole command line as typed after the program: "skinning ARG1 ARG2 ...".
  const std::string& commandLine() const { return commandLine_; }

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::vector<std::string>> values_;
  bool help_ = false;
  std::string commandLine_;
};

}  // namespace skinning::cli
