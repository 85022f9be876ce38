#pragma once
// A new file appears whole or not at all: it is written under a temporary name beside its final
// one, synced, and renamed into place (host code only).
#include <functional>
#include <string>

namespace shoal::detail {

/// The temporary name write_atomically uses for path in this process.
std::string temporary_path(const std::string& path);

/// Calls write(temporary), then syncs the temporary file and renames it to path (replacing any
/// file there), then syncs the directory. If write or a step after it throws, the temporary file
/// is removed and path is untouched. Failures of the steps throw detail::Problem.
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

}  // namespace shoal::detail
