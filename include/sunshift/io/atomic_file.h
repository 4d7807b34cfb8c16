// AtomicFile: write a file under a temporary name in its target folder, then rename it.
//
// rename(2) within one file system replaces the target in one step, so readers (and a job
// killed mid-write) see either the old file, or no file, or the complete new one - never a
// truncated one. The temporary name starts with '.' and holds the process id, so stray ones
// from a killed process are easy to spot and never collide between render-farm nodes.
#pragma once

#include <string>

#include <sunshift/core/status.h>

namespace sunshift::io {

/// Used for every output sunshift writes (images, scene bundles, the LUT cache); public so that
/// tools built on the library write the same way.
class AtomicFile {
public:
    AtomicFile() = default;
    ~AtomicFile();  ///< removes the temporary file unless commit() succeeded
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    /// Reserve a fresh temporary file beside `target` (created empty, exclusively).
    Status open(const std::string& target);
    const std::string& temp_path() const { return m_temp; }
    /// Flush the temporary file to disk and rename it over the target.
    Status commit();

private:
    std::string m_target;
    std::string m_temp;
    bool m_committed = false;
};

/// Write `text` to `path` through an AtomicFile (a scene.json, a saved command line).
Status write_text_atomic(const std::string& path, const std::string& text);

}  // namespace sunshift::io
