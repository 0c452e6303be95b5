// The two folders of the build (tests/support/paths.hpp), the only test file that names them.
#include "support/paths.hpp"

const char* rinskit::test::source_dir() { return RINSKIT_TEST_SOURCE_DIR; }
const char* rinskit::test::cli_path() { return RINSKIT_TEST_CLI; }
