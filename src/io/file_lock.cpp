// Advisory cache locks (see include/sunshift/io/file_lock.h).
#include <sunshift/io/file_lock.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace sunshift::io {

std::string FileLock::lock_path_for(const std::string& target) {
    const std::filesystem::path p(target);
    const std::filesystem::path dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
    return (dir / ("." + p.filename().string() + ".lock")).string();
}

Status FileLock::acquire(const std::string& lock_path, double timeout_s, const std::function<void()>& on_wait,
                         const std::function<bool()>& stop) {
    release();
    m_waited = false;
    const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) return Status::io_error(lock_path + ": cannot create the lock file: " + std::strerror(errno));
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
        if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
            m_fd = fd;
            return Status::ok();
        }
        if (errno != EWOULDBLOCK && errno != EINTR) {
            const int err = errno;
            ::close(fd);
            return Status::io_error(lock_path + ": cannot lock: " + std::strerror(err));
        }
        if (!m_waited) {
            m_waited = true;
            if (on_wait) on_wait();
        }
        if (stop && stop()) {
            ::close(fd);
            return Status::cancelled(lock_path + ": cancelled while waiting for the lock");
        }
        const double waited_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (waited_s >= timeout_s) {
            ::close(fd);
            return Status::io_error(lock_path + ": still locked by another process after " +
                                    std::to_string(int(timeout_s)) + " s");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
}

void FileLock::release() {
    if (m_fd < 0) return;
    ::flock(m_fd, LOCK_UN);
    ::close(m_fd);
    m_fd = -1;
}

}  // namespace sunshift::io
