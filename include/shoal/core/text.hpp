#pragma once
/// Numbers and durations as every command's messages and files print them, written once.
#include <string>

namespace shoal {

/// The shortest text that reads back to exactly v ("0.01", "1e-10", "9"): an option's value in a
/// message names exactly what was given.
std::string exact(double v);

/// v with `digits` significant digits, as printf's "%.*g" ("%g" at 6): "0.333333", "1e+06".
std::string significant(double v, int digits = 6);

/// A duration rounded to the second as a clock shows it, for ETAs: "4:05" under an hour,
/// "1:02:03" past it (hours go on past a day), or "2d 3:04:05" past a day where days_past_24h.
std::string clock_time(double seconds, bool days_past_24h = false);

}  // namespace shoal
