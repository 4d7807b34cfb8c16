// Test runner: Catch2 with one extra option, --update-golden (see support/image_compare.h).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "support/test_env.h"

int main(int argc, char* argv[]) {
    Catch::Session session;
    bool update = false;
    using namespace Catch::clara;
    session.cli(session.cli() |
                Opt(update)["--update-golden"]("rewrite the golden references from this run"));
    if (int rc = session.applyCommandLine(argc, argv)) return rc;
    sunshift::test::set_update_golden(update);
    return session.run();
}
