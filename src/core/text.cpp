#include "shoal/core/text.hpp"

#include <charconv>
#include <cstdio>

namespace shoal {

std::string exact(double v) {
  char text[64];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

std::string significant(double v, int digits) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

std::string clock_time(double seconds, bool days_past_24h) {
  const long s = long(seconds + 0.5);
  char text[48];
  if (days_past_24h && s >= 86400)
    std::snprintf(text, sizeof text, "%ldd %ld:%02ld:%02ld", s / 86400, s / 3600 % 24,
                  s / 60 % 60, s % 60);
  else if (s >= 3600)
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

}  // namespace shoal
