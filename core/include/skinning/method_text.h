#pragma once
// Methods written as text, as the tools take them on their command lines and
// label them in reports: a name, optionally with its parameters in parentheses.
//
//   "lbs"   "perface"   "lbs(max-influences=4)"   "bbw(order=3,max-iterations=100)"
//
// A list separates methods by commas outside parentheses:
//   "lbs,dqs,lbs(max-influences=2)"
#include <string>
#include <vector>

#include "skinning/session.h"

namespace skinning {

// Throws Error for unbalanced parentheses, empty names, text after ')' and a
// parameter that is not key=value. Empty items of a list are skipped.
std::vector<MethodChoice> parseMethodList(const std::string& text);
// Exactly one method (Error otherwise).
MethodChoice parseMethod(const std::string& text);
// "name" or "name(k=v,k2=v2)": parseMethod reads it back.
std::string methodLabel(const MethodChoice& method);
// Splits text at the commas outside parentheses ("a=x(1,2),b=y" -> "a=x(1,2)", "b=y").
std::vector<std::string> splitOutsideParentheses(const std::string& text);

}  // namespace skinning
