#include "skinning/io/text_reader.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "skinning/error.h"

namespace skinning::io {

TextReader::TextReader(const std::filesystem::path& path) : name_(path.string()) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(name_, 0, "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  content_ = buffer.str();
}

TextReader::TextReader(std::string name, std::string content)
    : name_(std::move(name)), content_(std::move(content)) {}

bool TextReader::nextLine() {
  tokens_.clear();
  if (pos_ >= content_.size()) return false;
  ++line_;
  std::size_t end = content_.find('\n', pos_);
  if (end == std::string::npos) end = content_.size();
  std::string_view line(content_.data() + pos_, end - pos_);
  pos_ = end + 1;
  std::size_t i = 0;
  auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    std::size_t start = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > start) tokens_.push_back(line.substr(start, i - start));
  }
  return true;
}

double TextReader::toDouble(std::string_view token) const {
  double value = 0;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  // from_chars takes no '+'; skip one, but not in front of another sign ("+-1").
  if (first != last && *first == '+' && (last - first == 1 || (first[1] != '-' && first[1] != '+'))) ++first;
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range) fail("number out of range: '" + std::string(token) + "'");
  if (ec != std::errc() || ptr != last) fail("not a number: '" + std::string(token) + "'");
  if (!std::isfinite(value)) fail("NaN or infinite value: '" + std::string(token) + "'");
  return value;
}

long long TextReader::toInteger(std::string_view token) const {
  long long value = 0;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+' && (last - first == 1 || (first[1] != '-' && first[1] != '+'))) ++first;
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range) fail("integer out of range: '" + std::string(token) + "'");
  if (ec != std::errc() || ptr != last) fail("not an integer: '" + std::string(token) + "'");
  return value;
}

void TextReader::fail(const std::string& message) const { throw FileError(name_, line_, message); }

}  // namespace skinning::io
