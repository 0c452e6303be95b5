#pragma once
/// @file
/// RINSKIT_SOURCE_DIR (the source folder) and RINSKIT_CLI (the built rinskit binary) of the test
/// programs, included in every test file (tests/CMakeLists.txt: -include). They are not string
/// literals defined on each file's command line: a folder in every test file's compilation made
/// it differ between two clones, and ccache hit none of them in another clone (a fresh clone, or
/// another worktree). The two strings are in tests/support/paths.cpp, one small file per build.
namespace rinskit::test {
const char* source_dir();
const char* cli_path();
}  // namespace rinskit::test

#define RINSKIT_SOURCE_DIR (::rinskit::test::source_dir())
#define RINSKIT_CLI (::rinskit::test::cli_path())
