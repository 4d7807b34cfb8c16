// Load-or-fill of one cache entry under its lock (see include/sunshift/io/cache_fill.h).
#include <sunshift/io/cache_fill.h>

#include <filesystem>

#include <sunshift/io/file_lock.h>

namespace sunshift::io {

Status fill_cache_entry(const std::string& path, const CacheFillSettings& settings, const ExecContext& ctx,
                        const std::function<Status()>& load, const std::function<Status()>& compute,
                        const std::function<Status()>& save, CacheFillOutcome& o) {
    namespace fs = std::filesystem;
    o = CacheFillOutcome{};
    Status last_load = Status::bad_input(path + ": not in the cache");
    const auto try_load = [&] {
        last_load = load();
        o.loaded = last_load.is_ok();
        return o.loaded;
    };
    if (!path.empty() && settings.read && try_load()) {
        ctx.log(LogLevel::info, "cache: loaded " + path);
        return Status::ok();
    }

    FileLock lock;
    if (!path.empty() && settings.write) {
        std::error_code ec;
        const fs::path parent = fs::path(path).parent_path();
        if (!parent.empty()) fs::create_directories(parent, ec);  // a failure shows in acquire
        const Status st = lock.acquire(
            FileLock::lock_path_for(path), settings.lock_timeout_s,
            [&] { ctx.log(LogLevel::info, "waiting for another process filling " + path); },
            [&] { return ctx.cancelled(); });
        if (st.code() == StatusCode::cancelled) return st;
        if (!st.is_ok()) ctx.warn(st.message() + "; computing without the lock");
        o.waited = lock.waited();
        // Look again under the lock: whoever held it before us has usually just filled it.
        if (lock.held() && settings.read && try_load()) {
            ctx.log(LogLevel::info, std::string("cache: loaded ") + path + (o.waited ? " (filled by another process)" : ""));
            return Status::ok();
        }
    }
    if (!path.empty() && settings.read && fs::exists(path)) ctx.warn(last_load.message() + "; recomputing");

    SUNSHIFT_RETURN_IF_ERROR(compute());
    o.computed = true;
    if (!path.empty() && settings.write) {
        const Status st = save();
        if (st.is_ok())
            o.saved = true;
        else
            ctx.warn(st.message() + " (continuing without the cache)");
    }
    if (!path.empty()) ctx.log(LogLevel::info, std::string("cache: computed ") + path + (o.saved ? " and saved it" : ""));
    return Status::ok();
}

}  // namespace sunshift::io
