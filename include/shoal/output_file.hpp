#pragma once
/// \brief What every command checks before it writes a file, and a text file written whole.
#include <string>

namespace shoal {

/// Throws UsageError unless a file can be made at path: "cannot write --out 'nodir/a.h5': no such
/// folder 'nodir'" (also: not a folder, permission denied, the path is a folder). `what` names the
/// path as the user gave it ("--out", "--json"). Call it before any work.
void check_output_path(const std::string& path, const std::string& what);

/// Writes text to path under a temporary name, synced and renamed into place. Throws
/// std::runtime_error naming path and the reason.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace shoal
