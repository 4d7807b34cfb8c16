// Small LUTs for fast atmosphere tests (computed once per test process).
#pragma once

#include <sunshift/atmosphere/luts.h>

namespace sunshift::test {

/// Reduced LUT sizes: the same model, coarser tables (about 100x less work than the default).
atmosphere::AtmosphereSettings small_atmosphere(int orders = 2);

/// The LUTs of small_atmosphere(orders), built on first use.
const atmosphere::AtmosphereLuts& small_luts(int orders = 2);

}  // namespace sunshift::test
