// Internal: the frame as an ordered list of passes (relight.cpp reads top to bottom as that
// list). A pass reads named buffers of the FrameState (frame_state.h) that earlier passes or
// the plan made, writes its own, reports its time under its name (--timings) and may publish
// layers (--aovs). Adding a pass: a file in src/render/passes/ defining a Pass, its line in
// passes.h and in kPasses (relight.cpp), its settings struct in
// include/sunshift/render/settings.h, and the buffers it writes in FrameState.
#pragma once

#include <string_view>
#include <vector>

#include <sunshift/core/status.h>

namespace sunshift::render {

struct FrameState;

/// How an input of a pass varies: with the photo only (made once by the plan and reused by
/// every frame of a sequence or an editing session), with the new sun (remade each frame),
/// or with frame settings that are not the sun (tone map, transfer scale...). The preview
/// and sequence work uses it to know what a sun drag must recompute.
enum class Varies { photo, sun, settings };

/// One input of a pass: a buffer of the plan or of the frame state, by name.
struct PassInput {
    std::string_view name;
    Varies varies;
};

/// What a pass is, for the list, the documentation and --timings.
struct PassInfo {
    std::string_view name;   ///< the --timings row, e.g. "Sky (new sun)"
    std::string_view paper;  ///< the paper section it implements, or "beyond the paper: ..."
    std::vector<PassInput> inputs;
    std::vector<std::string_view> outputs;  ///< buffers of the frame state it writes
    std::vector<std::string_view> layers;   ///< AOVs it publishes with keep_aovs
};

/// A pass of the frame. Stateless: everything it makes goes into the FrameState.
class Pass {
public:
    virtual ~Pass() = default;
    virtual const PassInfo& info() const = 0;
    /// Run for the frame in `f` (its inputs made by the passes before it).
    virtual Status run(FrameState& f) const = 0;
};

}  // namespace sunshift::render
