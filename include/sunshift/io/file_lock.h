// FileLock: an exclusive advisory lock on a small lock file, so that many processes sharing
// one cache folder (render-farm tasks starting together) fill each cache entry once.
//
// The lock is flock(2) on "<dir>/.<name>.lock". The kernel drops it when the holder exits,
// however it exits (a killed task never leaves a stale lock), and on Linux NFS clients it is
// emulated with fcntl byte-range locks, so it holds across nodes on an NFS share with a lock
// manager. The lock file itself is never removed: unlinking it while another process waits on
// the old inode would let two processes hold "the" lock at once. The pattern it serves:
//   try to load; on a miss take the lock; try to load again (the holder before us may have
//   filled it); compute and write atomically (io::AtomicFile); release.
#pragma once

#include <functional>
#include <string>

#include <sunshift/core/status.h>

namespace sunshift::io {

class FileLock {
public:
    FileLock() = default;
    ~FileLock() { release(); }
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;

    /// The lock file that guards `target`: ".<file name>.lock" beside it.
    static std::string lock_path_for(const std::string& target);

    /// Take the lock on `lock_path` (created if missing). When another process holds it,
    /// `on_wait` is called once and the lock is polled every 20 ms until it is free (ok),
    /// `stop()` returns true (cancelled) or `timeout_s` seconds have passed (io_error). A
    /// folder where the lock file cannot be created is an io_error too: callers then go on
    /// without the lock (their writes stay atomic; only the work may be done twice).
    Status acquire(const std::string& lock_path, double timeout_s, const std::function<void()>& on_wait = {},
                   const std::function<bool()>& stop = {});
    bool held() const { return m_fd >= 0; }
    /// Whether acquire() had to wait for another holder.
    bool waited() const { return m_waited; }
    void release();

private:
    int m_fd = -1;
    bool m_waited = false;
};

}  // namespace sunshift::io
