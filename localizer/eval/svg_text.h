#pragma once

// Text inside the SVG plots of the evaluations.

#include <string>

namespace rl::eval {

// `s` as SVG character data: '<', '>' and '&' escaped (titles, labels, file names).
inline std::string SvgEscape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

}  // namespace rl::eval
