#pragma once
// The comma-separated fields of one line of a CSV file written by the project
// (io::writeVertexCsv): fields in "..." may hold commas, "" is a quote. For
// tests that read such files back.
#include <string>
#include <vector>

namespace skinning::test {

inline std::vector<std::string> csvFields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += ch;
    }
  }
  return fields;
}

}  // namespace skinning::test
