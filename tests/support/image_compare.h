// The golden-image harness: compare an image file with a reference under tests/golden.
//
// Comparison is OpenImageIO's ImageBufAlgo::compare with idiff's rules: a pixel "fails" when
// any channel differs by more than `fail`; the case fails when more than `fail_percent` % of
// the pixels fail, or when any channel differs by more than `hard_fail`. On failure the
// actual image and a diff image (|actual - ref| x 10) are written to
// build/test-output/<case>/. Running the tests with --update-golden copies the actual image
// over the reference instead (review the images before committing them).
#pragma once

#include <filesystem>
#include <string>

namespace sunshift::test {

/// idiff-style thresholds, on values as stored (8-bit PNG: code / 255).
struct CompareThresholds {
    double fail = 0.004;       ///< per-channel error counted as a failing pixel (~1 code of 255)
    double fail_percent = 0.5; ///< % of pixels allowed to fail
    double hard_fail = 0.03;   ///< any error above this fails the case
};

/// The thresholds every golden test uses unless it names a reason to differ.
inline constexpr CompareThresholds kGoldenThresholds{};

struct CompareOutcome {
    bool passed = false;
    bool updated = false;  ///< --update-golden wrote the reference
    std::string report;    ///< one paragraph: errors, PSNR, where the images were written
};

/// Compare `actual` (an image file) with tests/golden/<case_name>/ref/<ref_name>.
CompareOutcome compare_with_golden(const std::string& case_name, const std::string& ref_name,
                                   const std::filesystem::path& actual,
                                   const CompareThresholds& thresholds = kGoldenThresholds);

/// Compare two image files with the same rules (no update, no output).
CompareOutcome compare_files(const std::filesystem::path& a, const std::filesystem::path& b,
                             const CompareThresholds& thresholds = kGoldenThresholds);

}  // namespace sunshift::test
