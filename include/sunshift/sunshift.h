// Umbrella header: the whole public API of sunshift.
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
#include <sunshift/pipeline/pipeline.h>
#include <sunshift/post/exposure.h>
#include <sunshift/post/settings.h>
#include <sunshift/version.h>
