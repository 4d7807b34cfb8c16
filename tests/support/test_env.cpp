// Test environment: paths from the build, temporary folders, running the CLI.
#include "test_env.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <sys/wait.h>
#include <unistd.h>

namespace sunshift::test {
namespace fs = std::filesystem;
namespace {
bool g_update_golden = false;  // set once by main() before any test runs

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}
}  // namespace

fs::path golden_dir() { return SUNSHIFT_TEST_GOLDEN_DIR; }

fs::path photo(const std::string& name) {
    const fs::path p = fs::path(SUNSHIFT_TEST_SOURCE_DIR) / "data" / "photos" / name;
    if (!fs::is_regular_file(p))
        throw std::runtime_error("test photo " + p.string() + " is not shipped (tests/data/photos/SOURCES.md)");
    return p;
}

fs::path collection_dir() {
    const fs::path p = SUNSHIFT_TEST_PHOTOS_DIR;
    if (!fs::is_directory(p))
        throw std::runtime_error("the shared photo collection is not at " + p.string() +
                                 " (configure with -DSUNSHIFT_PHOTOS_DIR=...)");
    return p;
}

fs::path collection_photo(const std::string& name) { return collection_dir() / name; }
fs::path example_photo() { return fs::path(SUNSHIFT_TEST_EXAMPLES_DIR) / "photos" / "sunset_sun_low_mountains.jpg"; }
fs::path cli_path() { return SUNSHIFT_TEST_CLI; }

fs::path output_dir(const std::string& name) {
    const fs::path p = fs::path(SUNSHIFT_TEST_OUTPUT_DIR) / name;
    fs::create_directories(p);
    return p;
}

bool update_golden() { return g_update_golden; }
void set_update_golden(bool on) { g_update_golden = on; }

TempDir::TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "sunshift-test-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    m_path = tmpl;
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(m_path, ec);
}

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

RunResult run_cli(const std::string& args) {
    TempDir dir;
    const fs::path out = dir / "stdout", err = dir / "stderr";
    const std::string cmd = quote(cli_path().string()) + " " + args + " </dev/null >" +
                            quote(out.string()) + " 2>" + quote(err.string());
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

}  // namespace sunshift::test
