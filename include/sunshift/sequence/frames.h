// Frames of a sequence as independent jobs: which frames a run or a render-farm task renders,
// and the file each one goes to.
//
// Frame N's bytes depend only on the inputs, the flags and N, so any partition of the frames
// over runs, tasks and machines gives the same files. A task takes its frames in one of three
// ways: a chunk K/N of the list (contiguous, sizes differ by at most one), an index I of
// `count` tasks (the same partition, 0-based, for schedulers that number tasks), or a
// scheduler's array task ID with its step (Slurm's --array=1-240:10 gives task IDs 1, 11, 21,
// ... and SLURM_ARRAY_TASK_STEP 10: task ID t renders frames t .. t + step - 1).
#pragma once

#include <string>
#include <vector>

#include <sunshift/core/status.h>

namespace sunshift::sequence {

/// first..last (inclusive) every `step`: "7", "1-240", "10-20:2". Frames are >= 0.
struct FrameRange {
    int first = 1, last = 1, step = 1;
};
Status parse_frame_range(const std::string& text, FrameRange& out);
std::vector<int> frames_of(const FrameRange& range);

/// Chunk `k` (1-based) of `n` of `frames`: contiguous, the first (size % n) chunks one longer.
Status chunk_of(const std::vector<int>& frames, int k, int n, std::vector<int>& out);

/// The frames of array task `task_id` whose array step is `step`: those in [task_id,
/// task_id + step - 1].
std::vector<int> array_task_frames(const std::vector<int>& frames, int task_id, int step);

/// The file of frame `frame`: the pattern's one run of '#' replaced by the zero-padded number
/// (frame.####.png -> frame.0007.png), or a printf "%0Nd". invalid_argument for a pattern with
/// none or more than one.
Status frame_path(const std::string& pattern, int frame, std::string& out);

}  // namespace sunshift::sequence
