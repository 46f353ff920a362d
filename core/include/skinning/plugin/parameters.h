#pragma once
// Parameters that a plugin declares once and that the CLI (--param key=value),
// the GUI (one widget per parameter) and the tests all use.
#include <limits>
#include <string>
#include <variant>
#include <vector>

namespace skinning {

enum class ParameterType { Number, Integer, Bool, Choice, FilePath };
const char* toString(ParameterType type);

// double for Number, long long for Integer, bool for Bool, std::string for Choice and FilePath.
using ParameterValue = std::variant<double, long long, bool, std::string>;

struct ParameterSpec {
  std::string name;
  ParameterType type = ParameterType::Number;
  ParameterValue defaultValue = 0.0;
  double minimum = -std::numeric_limits<double>::infinity();  // Number and Integer
  double maximum = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // Choice
  std::string help;

  static ParameterSpec number(std::string name, double value, double min, double max, std::string help);
  static ParameterSpec integer(std::string name, long long value, long long min, long long max, std::string help);
  static ParameterSpec flag(std::string name, bool value, std::string help);
  static ParameterSpec choice(std::string name, std::string value, std::vector<std::string> choices, std::string help);
  static ParameterSpec filePath(std::string name, std::string value, std::string help);
};

// Current values of a declared parameter list; starts at the defaults.
class ParameterSet {
 public:
  ParameterSet() = default;
  explicit ParameterSet(std::vector<ParameterSpec> specs);

  // Parses `text` for the named parameter. Throws Error for an unknown name (the
  // message lists the known ones), unparsable text, a value out of range or not
  // among the choices.
  void set(const std::string& name, const std::string& text);
  void set(const std::string& name, const ParameterValue& value);
  // Parses "key=value".
  void assign(const std::string& keyEqualsValue);

  double number(const std::string& name) const;
  long long integer(const std::string& name) const;
  bool flag(const std::string& name) const;
  const std::string& text(const std::string& name) const;  // Choice and FilePath
  std::string toText(const std::string& name) const;       // any type, for display

  const std::vector<ParameterSpec>& specs() const { return specs_; }
  const ParameterSpec& spec(const std::string& name) const;

 private:
  std::size_t indexOf(const std::string& name) const;
  std::vector<ParameterSpec> specs_;
  std::vector<ParameterValue> values_;
};

}  // namespace skinning
