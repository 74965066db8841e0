// Shared by the measure benches: a failure reason with its numbers taken out,
// so that reasons which differ only in their figures are counted together.
#pragma once

#include <cstddef>
#include <string>

namespace lidcal::bench {

// Every run of digits and points (with a minus sign before a digit) becomes
// one '#'; the result is cut to max_chars.
inline std::string ReasonKind(const std::string& reason, size_t max_chars) {
  std::string k;
  for (size_t i = 0; i < reason.size(); ++i) {
    const char ch = reason[i];
    const bool digit = ch >= '0' && ch <= '9';
    const bool number =
        digit || ch == '.' ||
        (ch == '-' && i + 1 < reason.size() && reason[i + 1] >= '0' && reason[i + 1] <= '9');
    if (number) {
      if (k.empty() || k.back() != '#') k += '#';
    } else {
      k += ch;
    }
  }
  return k.substr(0, max_chars);
}

}  // namespace lidcal::bench
