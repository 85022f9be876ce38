// The one place the build's path of `shoal` is compiled in (a definition on this file alone, so
// that the tests' other objects do not depend on where the project was cloned).
#include "cli_fixture.hpp"

namespace shoal::test {

const char* built_shoal_executable() { return SHOAL_EXECUTABLE; }

}  // namespace shoal::test
