// Umbrella header: the whole public API of sunshift.
//
/// Principles shared by every stage of the library:
///  - Pixels are linear float Rec.709 in memory (ImageF); files are decoded and encoded only
///    at the edges (io/).
///  - Each stage takes its own settings struct by const reference and an ExecContext; there
///    are no globals and no environment variables below the CLI.
///  - Every per-pixel loop runs through parallel_tiles(); the result is bit-identical for any
///    thread count and tile size. Randomness is counter-based (core/rng.h); reductions use
///    deterministic_reduce().
///  - Errors are returned as Status with a one-line message naming the file or setting; the
///    library never prints and never exits.
///  - Outputs are written atomically and carry the version, command line and parameters.
#pragma once

#include <sunshift/core/color.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/core/parallel.h>
#include <sunshift/core/rng.h>
#include <sunshift/core/roi.h>
#include <sunshift/core/stats.h>
#include <sunshift/core/status.h>
#include <sunshift/core/timer.h>
#include <sunshift/io/image_info.h>
#include <sunshift/io/image_io.h>
#include <sunshift/io/settings.h>
#include <sunshift/post/convert.h>
#include <sunshift/post/exposure.h>
#include <sunshift/post/settings.h>
#include <sunshift/post/tonemap.h>
#include <sunshift/version.h>
