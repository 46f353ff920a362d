#pragma once
// Locale-independent parsing of one number token, shared by the file readers
// (TextReader) and the command-line parser.
//
// Rules, the same for both functions:
//   - the whole of `text` must be the number: no leading or trailing spaces, no
//     trailing characters ("1,5" and " 1" are not numbers);
//   - one leading '+' is accepted ("+1"), but not in front of another sign ("+-1",
//     "++1") and not alone ("+");
//   - doubles are read with std::from_chars (decimal or scientific notation, the
//     same result in every locale); NaN and infinity are refused, and so are
//     values that overflow or underflow a double ("1e999", "1e-400");
//   - integers are decimal and must fit a long long.
#include <string>
#include <string_view>

namespace skinning::io {

enum class NumberStatus {
  Ok,          // `value` holds the number
  NotANumber,  // empty, garbage, trailing characters, a second sign, a fraction for an integer
  OutOfRange,  // does not fit a double (overflow or underflow) or a long long
  NotFinite,   // "nan", "inf", "infinity" (any case, any sign)
};

// Parses `text` as a double. Input: one token. Output: the status; `value` is
// set only when the status is Ok.
NumberStatus parseDouble(std::string_view text, double& value);

// Parses `text` as a decimal integer. Input: one token. Output: the status
// (never NotFinite); `value` is set only when the status is Ok.
NumberStatus parseInteger(std::string_view text, long long& value);

// A message for a failed parse of `text`, `integer` telling which function was
// used, e.g. "not a number: 'x'", "not an integer: '1.5'", "number out of range:
// '1e999'", "integer too large: '99999999999999999999'", "NaN or infinite value:
// 'inf'". Returns "" for NumberStatus::Ok.
std::string describe(NumberStatus status, std::string_view text, bool integer);

// The shortest decimal text that parseDouble reads back to exactly `x` (e.g.
// "1.6249996185302734", "0.5", "1e-07"), for messages that compare numbers.
std::string exactText(double x);

}  // namespace skinning::io
