// Small LUTs for fast atmosphere tests (computed once per test process).
#pragma once

#include <sunshift/atmosphere/luts.h>

namespace sunshift::test {

/// Reduced LUT sizes: the same model, coarser tables (about 100x less work than the default).
atmosphere::AtmosphereSettings small_atmosphere(int orders = 2);

/// The LUTs of small_atmosphere(orders), built on first use.
const atmosphere::AtmosphereLuts& small_luts(int orders = 2);

/// The LUTs at the default settings (Bruneton's sizes, 4 orders), through the on-disk cache
/// in build/test-output/atmosphere-cache: computed once per build tree (about 10 s), then
/// loaded.
const atmosphere::AtmosphereLuts& default_luts();

}  // namespace sunshift::test
