#include "skinning/io/number_parsing.h"

#include <charconv>
#include <cmath>
#include <system_error>

namespace skinning::io {
namespace {

// Drops one leading '+' (std::from_chars accepts only '-'), unless it is alone or
// followed by another sign; those are left for from_chars to refuse.
std::string_view withoutPlus(std::string_view text) {
  if (text.size() >= 2 && text[0] == '+' && text[1] != '+' && text[1] != '-') text.remove_prefix(1);
  return text;
}

// Maps a from_chars result over `text` to a status; trailing characters win
// over a range error ("1e999x" is not a number).
NumberStatus status(std::string_view text, const std::from_chars_result& result) {
  if (result.ec == std::errc::invalid_argument) return NumberStatus::NotANumber;
  if (result.ptr != text.data() + text.size()) return NumberStatus::NotANumber;
  if (result.ec == std::errc::result_out_of_range) return NumberStatus::OutOfRange;
  if (result.ec != std::errc()) return NumberStatus::NotANumber;
  return NumberStatus::Ok;
}

}  // namespace

NumberStatus parseDouble(std::string_view text, double& value) {
  text = withoutPlus(text);
  double parsed = 0;
  const NumberStatus s = status(text, std::from_chars(text.data(), text.data() + text.size(), parsed));
  if (s != NumberStatus::Ok) return s;
  if (!std::isfinite(parsed)) return NumberStatus::NotFinite;
  value = parsed;
  return NumberStatus::Ok;
}

NumberStatus parseInteger(std::string_view text, long long& value) {
  text = withoutPlus(text);
  long long parsed = 0;
  const NumberStatus s = status(text, std::from_chars(text.data(), text.data() + text.size(), parsed));
  if (s == NumberStatus::Ok) value = parsed;
  return s;
}

std::string describe(NumberStatus status, std::string_view text, bool integer) {
  std::string message;
  switch (status) {
    case NumberStatus::Ok:
      return message;
    case NumberStatus::NotANumber:
      message = integer ? "not an integer" : "not a number";
      break;
    case NumberStatus::OutOfRange:
      if (!integer)
        message = "number out of range";
      else
        message = !text.empty() && text[0] == '-' ? "integer too large in magnitude" : "integer too large";
      break;
    case NumberStatus::NotFinite:
      message = "NaN or infinite value";
      break;
  }
  message.append(": '").append(text).append("'");
  return message;
}

}  // namespace skinning::io

namespace skinning::io {

std::string exactText(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

}  // namespace skinning::io
