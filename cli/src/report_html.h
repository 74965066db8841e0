// Small HTML helpers shared by report.html's parts.
#pragma once

#include <iomanip>
#include <sstream>
#include <string>

namespace lidcal::cli {

inline std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// `v` with `decimals` fixed decimals.
inline std::string Num(double v, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << v;
  return s.str();
}

}  // namespace lidcal::cli
