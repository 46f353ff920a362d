#include "skinning/io/text_reader.h"

#include <fstream>
#include <sstream>
#include <system_error>

#include "skinning/error.h"
#include "skinning/io/number_parsing.h"

namespace skinning::io {

TextReader::TextReader(const std::filesystem::path& path) : name_(path.string()) {
  // An ifstream opens a directory without complaint and reads nothing from it,
  // which readers would take for an empty file.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(name_, 0, "is a directory, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(name_, 0, "cannot open file");
  std::ostringstream buffer;
  if (in.peek() != std::ifstream::traits_type::eof()) buffer << in.rdbuf();
  if (in.bad()) throw FileError(name_, 0, "read error");
  content_ = buffer.str();
  checkEncoding();
}

TextReader::TextReader(std::string name, std::string content) : name_(std::move(name)), content_(std::move(content)) {
  checkEncoding();
}

void TextReader::checkEncoding() {
  const std::string_view text(content_);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  if (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")
    throw FileError(name_, 0, "UTF-16 text is not supported; save the file as UTF-8 or ASCII");
}

bool TextReader::nextLine() {
  tokens_.clear();
  if (pos_ >= content_.size()) return false;
  ++line_;
  std::size_t end = content_.find_first_of("\r\n", pos_);
  if (end == std::string::npos) end = content_.size();
  const std::string_view line(content_.data() + pos_, end - pos_);
  // One break: "\n", "\r" or "\r\n".
  pos_ = end + (content_.compare(end, 2, "\r\n") == 0 ? 2 : 1);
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
