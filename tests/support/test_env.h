// Paths and helpers shared by the tests: where the goldens, the photos, the CLI
// binary and the per-test output folder are (set by tests/CMakeLists.txt).
#pragma once

#include <filesystem>
#include <string>

namespace sunshift::test {

/// tests/golden in the source tree.
std::filesystem::path golden_dir();
/// A real photograph shipped with the tests (tests/data/photos, SOURCES.md beside them).
/// Throws when it is not there: every test that uses one runs on a clone alone.
std::filesystem::path photo(const std::string& name);
/// The project's whole shared collection of photographs (../shared/photos beside the
/// checkout, or -DSUNSHIFT_PHOTOS_DIR). Only tests tagged [collection] use it; CMake registers
/// them only when the folder exists. Throws when it is missing.
std::filesystem::path collection_dir();
std::filesystem::path collection_photo(const std::string& name);
/// The example photograph shipped in examples/photos.
std::filesystem::path example_photo();
/// The sunshift executable.
std::filesystem::path cli_path();
/// build/test-output/<name>, created empty-or-existing.
std::filesystem::path output_dir(const std::string& name);
/// True when the run was started with --update-golden.
bool update_golden();
void set_update_golden(bool on);

/// A fresh empty temporary folder, removed when the object dies.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return m_path; }
    std::filesystem::path operator/(const std::string& name) const { return m_path / name; }

private:
    std::filesystem::path m_path;
};

/// Result of running a command line through the shell.
struct RunResult {
    int exit_code = -1;
    std::string out;
    std::string err;
};
/// Run `sunshift <args>` (args already shell-quoted), capturing stdout and stderr.
RunResult run_cli(const std::string& args);

/// Shell-quote one argument.
std::string quote(const std::string& s);

}  // namespace sunshift::test
