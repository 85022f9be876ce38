// The one place the build's path of `shoal` and the source folder are compiled in (a definition on this file alone, so
// that the tests' other objects do not depend on where the project was cloned).
#include "cli_fixture.hpp"

namespace shoal::test {

const char* built_shoal_executable() { return SHOAL_EXECUTABLE; }
const char* source_folder() { return SHOAL_SOURCE_DIR; }

}  // namespace shoal::test
