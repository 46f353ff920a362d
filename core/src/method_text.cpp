#include "skinning/method_text.h"

#include <sstream>

#include "skinning/error.h"

namespace skinning {

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}
}  // namespace

std::vector<MethodChoice> parseMethodList(const std::string& text) {
  std::vector<MethodChoice> out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t stop = text.find_first_of(",(", i);
    MethodChoice m{trim(text.substr(i, stop == std::string::npos ? std::string::npos : stop - i)), {}};
    i = stop == std::string::npos ? text.size() : stop;
    const bool parenthesis = i < text.size() && text[i] == '(';
    if (parenthesis) {
      const std::size_t close = text.find(')', i);
      if (close == std::string::npos) throw Error("'" + text + "': '(' without ')'");
      std::stringstream inner(text.substr(i + 1, close - i - 1));
      for (std::string p; std::getline(inner, p, ',');)
        if (!trim(p).empty()) {
          if (trim(p).find('=') == std::string::npos)
            throw Error("'" + text + "': parameter '" + trim(p) + "' of " + m.name + " is not key=value");
          m.parameters.push_back(trim(p));
        }
      i = close + 1;
      if (i < text.size() && text[i] != ',') throw Error("'" + text + "': expected ',' after ')'");
    }
    if (m.name.empty()) {
      if (parenthesis) throw Error("'" + text + "': empty method name");
    } else {
      if (m.name.find(')') != std::string::npos) throw Error("'" + text + "': ')' without '('");
      out.push_back(std::move(m));
    }
    if (i < text.size()) ++i;  // the ','
  }
  return out;
}

std::string methodLabel(const MethodChoice& m) {
  std::string s = m.name;
  for (std::size_t k = 0; k < m.parameters.size(); ++k) s += (k == 0 ? "(" : ",") + m.parameters[k];
  return m.parameters.empty() ? s : s + ")";
}

MethodChoice parseMethod(const std::string& text) {
  const auto list = parseMethodList(text);
  if (list.size() != 1) throw Error("'" + text + "': expected one method, name or name(key=value,...)");
  return list.front();
}

std::vector<std::string> splitOutsideParentheses(const std::string& text) {
  std::vector<std::string> parts(1);
  int depth = 0;
  for (char ch : text) {
    if (ch == '(') ++depth;
    if (ch == ')') --depth;
    if (ch == ',' && depth == 0)
      parts.emplace_back();
    else
      parts.back() += ch;
  }
  return parts;
}

}  // namespace skinning
