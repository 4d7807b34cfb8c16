# Compiler flags for sunshift's own targets: warnings, floating-point policy, ISA, sanitizers.
# Dependency headers are included as SYSTEM so these warnings are ours alone.
function(sunshift_target_flags target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                             -Wno-missing-field-initializers)
    # Floating point: IEEE semantics as written. No -ffast-math (it reorders sums and drops
    # NaN checks) and no contraction of a*b+c into FMA, so scalar results do not depend on
    # whether the target ISA has FMA.
    target_compile_options(${target} PRIVATE -ffp-contract=off -fno-fast-math)
    # No trap handlers are installed, so floating-point operations may be evaluated
    # speculatively: branch-free per-pixel code (selects) then vectorises. Results are
    # unchanged (IEEE operations, same order).
    target_compile_options(${target} PRIVATE -fno-trapping-math)
    if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND SUNSHIFT_ARCH)
        target_compile_options(${target} PRIVATE -march=${SUNSHIFT_ARCH})
    endif()
    if(SUNSHIFT_SANITIZE)
        target_compile_options(${target} PRIVATE -fsanitize=${SUNSHIFT_SANITIZE}
                                                 -fno-omit-frame-pointer -fno-sanitize-recover=all)
        target_link_options(${target} PRIVATE -fsanitize=${SUNSHIFT_SANITIZE})
        # GCC 12 reports false -Wmaybe-uninitialized inside libstdc++ <regex> (pulled in by
        # Catch2) once sanitizer instrumentation changes inlining.
        target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
endfunction()
