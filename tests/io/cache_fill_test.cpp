// The cache lock: one fill for many processes sharing a cache folder (io/file_lock.h,
// io/cache_fill.h). flock(2) locks belong to an open file description, so two FileLocks in
// one process exclude each other exactly as two processes do: threads stand in for tasks.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <sunshift/io/atomic_file.h>
#include <sunshift/io/cache_fill.h>
#include <sunshift/io/file_lock.h>

#include "support/test_env.h"

using namespace sunshift;
namespace fs = std::filesystem;

TEST_CASE("file lock: a second holder waits, times out, is cancelled, then gets it", "[io][cache]") {
    test::TempDir dir;
    const std::string path = io::FileLock::lock_path_for((dir / "entry.bin").string());
    CHECK(fs::path(path).filename() == ".entry.bin.lock");
    io::FileLock a, b;
    REQUIRE(a.acquire(path, 1.0).is_ok());
    CHECK(a.held());
    CHECK_FALSE(a.waited());
    int waits = 0;
    const Status timed_out = b.acquire(path, 0.1, [&] { ++waits; });
    CHECK(timed_out.code() == StatusCode::io_error);
    CHECK(waits == 1);
    CHECK_FALSE(b.held());
    CHECK(b.acquire(path, 10.0, {}, [] { return true; }).code() == StatusCode::cancelled);
    // Released by the holder while the other waits: it gets the lock and says it waited.
    std::thread release([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        a.release();
    });
    REQUIRE(b.acquire(path, 10.0).is_ok());
    release.join();
    CHECK(b.waited());
    CHECK(fs::exists(path));
}

TEST_CASE("cache fill: four tasks missing one entry compute it once, the others wait and load it",
          "[io][cache]") {
    test::TempDir dir;
    const std::string path = (dir / "cache" / "entry.txt").string();
    const ExecContext ctx;
    std::atomic<int> computes{0};
    constexpr int kTasks = 4;
    std::vector<io::CacheFillOutcome> outcomes(kTasks);
    std::vector<std::string> values(kTasks);
    std::vector<Status> results(kTasks);
    std::vector<std::thread> tasks;
    for (int t = 0; t < kTasks; ++t)
        tasks.emplace_back([&, t] {
            std::string& value = values[std::size_t(t)];
            const auto load = [&] {
                std::ifstream in(path);
                if (!in || !std::getline(in, value)) return Status::bad_input(path + ": missing");
                return Status::ok();
            };
            const auto compute = [&] {
                ++computes;
                std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a slow table
                value = "table";
                return Status::ok();
            };
            const auto save = [&] { return io::write_text_atomic(path, value + "\n"); };
            results[std::size_t(t)] =
                io::fill_cache_entry(path, io::CacheFillSettings{}, ctx, load, compute, save, outcomes[std::size_t(t)]);
        });
    for (auto& t : tasks) t.join();
    CHECK(computes == 1);
    int loaded = 0, saved = 0, waited = 0;
    for (int t = 0; t < kTasks; ++t) {
        CHECK(results[std::size_t(t)].is_ok());
        CHECK(values[std::size_t(t)] == "table");
        loaded += outcomes[std::size_t(t)].loaded;
        saved += outcomes[std::size_t(t)].saved;
        waited += outcomes[std::size_t(t)].waited;
    }
    CHECK(saved == 1);
    CHECK(loaded == kTasks - 1);
    CHECK(waited >= 1);  // the threads start together: at least one found the lock taken
}

TEST_CASE("cache fill: no lock to be had means computing alone with a warning, no path means no cache",
          "[io][cache]") {
    test::TempDir dir;
    // The cache "folder" is a regular file: neither the lock nor the entry can be created.
    std::ofstream(dir / "not-a-folder") << "x";
    const std::string path = (dir / "not-a-folder" / "entry.txt").string();
    std::vector<std::string> warnings;
    const ExecContext ctx(ExecSettings{}, [&](LogLevel level, const std::string& msg) {
        if (level == LogLevel::warning) warnings.push_back(msg);
    });
    int computes = 0;
    const auto load = [&] { return Status::bad_input("missing"); };
    const auto compute = [&] {
        ++computes;
        return Status::ok();
    };
    const auto save = [&] { return io::write_text_atomic(path, "x"); };
    io::CacheFillOutcome o;
    REQUIRE(io::fill_cache_entry(path, io::CacheFillSettings{}, ctx, load, compute, save, o).is_ok());
    CHECK(computes == 1);
    CHECK(o.computed);
    CHECK_FALSE(o.saved);
    REQUIRE(warnings.size() == 2);  // the lock, then the save
    CHECK(warnings[0].find("computing without the lock") != std::string::npos);

    // No cache at all: compute, never load or save.
    bool touched = false;
    const auto load2 = [&] {
        touched = true;
        return Status::ok();
    };
    const auto save2 = [&] {
        touched = true;
        return Status::ok();
    };
    REQUIRE(io::fill_cache_entry("", io::CacheFillSettings{}, ctx, load2, compute, save2, o).is_ok());
    CHECK(computes == 2);
    CHECK_FALSE(touched);
    // A compute error is returned.
    const auto fail = [] { return Status::internal("boom"); };
    CHECK(io::fill_cache_entry((dir / "e2").string(), io::CacheFillSettings{}, ctx, load, fail, save, o).code() ==
          StatusCode::internal);
}
