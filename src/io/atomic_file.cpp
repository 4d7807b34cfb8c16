// Atomic replacement of a file by write-to-temporary + fsync + rename.
#include <sunshift/io/atomic_file.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fcntl.h>
#include <unistd.h>

namespace sunshift::io {
namespace {

void fsync_path(const std::string& path, int flags) {
    const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
    if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
    }
}

}  // namespace

AtomicFile::~AtomicFile() {
    if (!m_temp.empty() && !m_committed) ::unlink(m_temp.c_str());
}

Status AtomicFile::open(const std::string& target) {
    namespace fs = std::filesystem;
    m_target = target;
    const fs::path p(target);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    const std::string base = p.filename().string();
    const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
    for (int attempt = 0; attempt < 100; ++attempt) {
        char suffix[96];
        std::snprintf(suffix, sizeof suffix, ".tmp-%ld-%llx-%d", long(::getpid()),
                      static_cast<unsigned long long>(stamp), attempt);
        const std::string candidate = (dir / ("." + base + suffix)).string();
        // O_EXCL reserves the name; mode 0666 is reduced by the umask as for any new file.
        const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            ::close(fd);
            m_temp = candidate;
            return Status::ok();
        }
        if (errno != EEXIST)
            return Status::io_error(target + ": cannot create a file in " + dir.string() + ": " +
                                    std::strerror(errno));
    }
    return Status::io_error(target + ": cannot find a free temporary name in " + dir.string());
}

Status AtomicFile::commit() {
    fsync_path(m_temp, O_RDONLY);
    if (::rename(m_temp.c_str(), m_target.c_str()) != 0)
        return Status::io_error(m_target + ": cannot move the finished file into place: " +
                                std::strerror(errno));
    m_committed = true;
    // Make the rename itself durable.
    const std::filesystem::path p(m_target);
    fsync_path(p.has_parent_path() ? p.parent_path().string() : std::string("."),
               O_RDONLY | O_DIRECTORY);
    return Status::ok();
}

Status write_text_atomic(const std::string& path, const std::string& text) {
    AtomicFile file;
    SUNSHIFT_RETURN_IF_ERROR(file.open(path));
    {
        std::ofstream out(file.temp_path(), std::ios::binary);
        out << text;
        if (!out.flush()) return Status::io_error(path + ": cannot write");
    }
    return file.commit();
}

}  // namespace sunshift::io
