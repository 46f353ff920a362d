#include "skinning/io/text_reader.h"

#include <fstream>
#include <sstream>
#include <system_error>

#include "mapped_file.h"
#include "skinning/error.h"
#include "skinning/io/number_parsing.h"

namespace skinning::io {

TextReader::TextReader(const std::filesystem::path& path) : name_(path.string()) {
  detail::FileBytes file = detail::readFileBytes(path, name_);
  mapping_ = std::move(file.owner);
  text_ = file.bytes;
  checkEncoding();
}

TextReader::TextReader(std::string name, std::string content) : name_(std::move(name)), content_(std::move(content)) {
  text_ = content_;
  checkEncoding();
}

TextReader::TextReader(std::string name, std::string_view part, int firstLine)
    : name_(std::move(name)), text_(part), line_(firstLine) {
  if (firstLine == 0) checkEncoding();  // a whole text: a byte-order mark is skipped, UTF-16 refused
}

void TextReader::checkEncoding() {
  const std::string_view text = text_;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  if (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")
    throw FileError(name_, 0, "UTF-16 text is not supported; save the file as UTF-8 or ASCII");
}

bool TextReader::nextLine() {
  tokens_.clear();
  if (pos_ >= text_.size()) return false;
  ++line_;
  // (find_first_of would search the two-character set once per character)
  std::size_t end = pos_;
  const std::size_t size = text_.size();
  const char* text = text_.data();
  while (end < size && text[end] != '\n' && text[end] != '\r') ++end;
  const std::string_view line = text_.substr(pos_, end - pos_);
  // One break: "\n", "\r" or "\r\n".
  pos_ = end + (text_.compare(end, 2, "\r\n") == 0 ? 2 : 1);
  auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; };
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > start) tokens_.push_back(line.substr(start, i - start));
  }
  return true;
}

double TextReader::toDouble(std::string_view token) const {
  double value = 0;
  const NumberStatus status = parseDouble(token, value);
  if (status != NumberStatus::Ok) fail(describe(status, token, false));
  return value;
}

long long TextReader::toInteger(std::string_view token) const {
  long long value = 0;
  const NumberStatus status = parseInteger(token, value);
  if (status != NumberStatus::Ok) fail(describe(status, token, true));
  return value;
}

void TextReader::fail(const std::string& message) const { throw FileError(name_, line_, message); }

}  // namespace skinning::io
