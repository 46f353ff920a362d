#pragma once
// Line-oriented text parsing shared by every reader (OBJ, .skel, .tgf, .dmat).
//
// TextReader loads a whole file and hands out its lines one by one, split into
// whitespace-separated tokens (spaces, tabs, '\v', '\f'). Any of LF, CRLF and a
// lone CR (old Mac files) ends a line, also mixed in one file; CRLF counts as one
// line break, so line numbers match what an editor shows. A UTF-8 byte-order mark
// at the start of the content is skipped; UTF-16 content (a FF FE or FE FF mark)
// is refused. Numbers are parsed locale-independently in double precision
// (number_parsing.h); every failure throws a FileError naming the file, the line
// and the offending token, so readers never have to format positions themselves.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace skinning::io {

// The whole of an input file as text, by the rules of every reader of the
// project: a regular file in full; a pipe or device (/dev/stdin, a process
// substitution) up to 256 MiB, refused beyond; a FIFO without a writer reads as
// empty instead of blocking. Throws FileError(name or path, 0, ...) for a
// folder, a file that cannot be opened or read, or one over the limit.
std::string readInputFile(const std::filesystem::path& path, const std::string& name = "");

class TextReader {
 public:
  // Reads the whole file. Throws FileError(path, 0, ...) if `path` is a directory
  // ("is a directory, expected a file"), cannot be opened or read, or is UTF-16.
  explicit TextReader(const std::filesystem::path& path);
  // Parses text that did not come from disk; `name` is used in messages. Throws
  // FileError(name, 0, ...) for UTF-16 content.
  TextReader(std::string name, std::string content);
  // Text owned elsewhere (it must stay valid while this reader is used): a part
  // of a file that readers parse in parallel pieces, starting at a line start,
  // whose first line is reported as line `firstLine` + 1; with firstLine 0 a
  // whole text, checked like the constructors above (BOM, UTF-16).
  TextReader(std::string name, std::string_view part, int firstLine);
  TextReader(const TextReader&) = delete;
  TextReader& operator=(const TextReader&) = delete;

  // The text not consumed yet (all of it, after a byte-order mark, before the
  // first nextLine()).
  std::string_view remaining() const { return text_.substr(pos_); }

  // Advances to the next line; false at end of file. Tokens of the line are in tokens().
  bool nextLine();
  const std::vector<std::string_view>& tokens() const { return tokens_; }
  // 1-based number of the current line (0 before the first nextLine()).
  int lineNumber() const { return line_; }
  const std::string& name() const { return name_; }

  // Conversions of a token of the current line (parseDouble / parseInteger of
  // number_parsing.h); they throw FileError at the current line on garbage, NaN,
  // infinity or out-of-range values, with describe()'s message.
  double toDouble(std::string_view token) const;
  long long toInteger(std::string_view token) const;

  // Throws FileError("FILE:LINE: message") at the current line.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  // Skips a UTF-8 byte-order mark; refuses UTF-16.
  void checkEncoding();

  std::string name_;
  std::string content_;                  // the text, when it did not come from a mapped file
  std::shared_ptr<const void> mapping_;  // the mapped file (unmapped when the last copy goes)
  std::string_view text_;                // what is parsed: content_ or the mapping
  std::size_t pos_ = 0;
  int line_ = 0;
  std::vector<std::string_view> tokens_;
};

}  // namespace skinning::io
