// fill_cache_entry: load a cache file, or compute it once for every process sharing the
// cache folder and save it (see file_lock.h for the lock and why it is safe).
//
// A task that finds the entry missing takes the entry's lock, looks again (a task before it
// may have filled it meanwhile), and only then computes and saves; tasks arriving while it
// computes wait on the lock and then load its file. Every write stays atomic, so a reader
// never sees a partial file, with or without the lock; when the lock cannot be had (a
// read-only folder, a timeout) the task computes on its own, which costs time, never
// correctness.
#pragma once

#include <functional>
#include <string>

#include <sunshift/core/exec.h>
#include <sunshift/core/status.h>

namespace sunshift::io {

struct CacheFillSettings {
    bool read = true;              ///< use a valid cached file
    bool write = true;             ///< store a freshly computed one (and take the lock for it)
    double lock_timeout_s = 1800;  ///< longest wait for another process's fill
};

/// What fill_cache_entry did.
struct CacheFillOutcome {
    bool loaded = false;    ///< taken from the cache
    bool waited = false;    ///< waited for another process holding the entry's lock
    bool computed = false;  ///< computed here
    bool saved = false;     ///< written to the cache
};

/// `load` returns ok when `path` held a valid entry (and filled the caller's data), `compute`
/// computes it, `save` writes it atomically. An empty `path` means no cache: compute only. A
/// rejected file is a warning ("<reason>; recomputing"), a failed save too; errors of
/// `compute` and a cancellation while waiting are returned.
Status fill_cache_entry(const std::string& path, const CacheFillSettings& settings, const ExecContext& ctx,
                        const std::function<Status()>& load, const std::function<Status()>& compute,
                        const std::function<Status()>& save, CacheFillOutcome& outcome);

}  // namespace sunshift::io
