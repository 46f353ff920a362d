#pragma once
// Line-oriented text parsing shared by every reader (OBJ, .skel, .tgf, .dmat).
//
// TextReader loads a whole file and hands out its lines one by one, split into
// whitespace-separated tokens. Numbers are parsed locale-independently with
// std::from_chars in double precision; every failure throws a FileError naming the
// file, the line and the offending token, so readers never have to format
// positions themselves.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace skinning::io {

class TextReader {
 public:
  // Throws FileError if the file cannot be opened.
  explicit TextReader(const std::filesystem::path& path);
  // Parses text that did not come from disk; `name` is used in messages.
  TextReader(std::string name, std::string content);

  // Advances to the next line; false at end of file. Tokens of the line are in tokens().
  bool nextLine();
  const std::vector<std::string_view>& tokens() const { return tokens_; }
  int lineNumber() const { return line_; }
  const std::string& name() const { return name_; }

  // Conversions of a token of the current line; they throw FileError on garbage,
  // NaN, infinity or (for integers) out-of-range values.
  double toDouble(std::string_view token) const;
  long long toInteger(std::string_view token) const;

  // Throws FileError("FILE:LINE: message") at the current line.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  std::string name_;
  std::string content_;
  std::size_t pos_ = 0;
  int line_ = 0;
  std::vector<std::string_view> tokens_;
};

}  // namespace skinning::io
