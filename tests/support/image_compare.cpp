// Golden-image comparison through OpenImageIO's ImageBufAlgo::compare.
#include "image_compare.h"

#include <cstdio>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "test_env.h"

namespace sunshift::test {
namespace fs = std::filesystem;
namespace {

CompareOutcome compare_bufs(OIIO::ImageBuf& a, OIIO::ImageBuf& b, const CompareThresholds& t) {
    CompareOutcome out;
    if (!a.read() || !b.read()) {
        out.report = "cannot read images: " + a.geterror() + " " + b.geterror();
        return out;
    }
    const auto& sa = a.spec();
    const auto& sb = b.spec();
    if (sa.width != sb.width || sa.height != sb.height || sa.nchannels != sb.nchannels) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "size differs: %dx%dx%d vs %dx%dx%d", sa.width, sa.height,
                      sa.nchannels, sb.width, sb.height, sb.nchannels);
        out.report = buf;
        return out;
    }
    const auto r = OIIO::ImageBufAlgo::compare(a, b, float(t.fail), float(t.fail));
    const double npix = double(sa.width) * sa.height;
    const double failing = 100.0 * double(r.nfail) / npix;
    out.passed = !r.error && r.maxerror <= t.hard_fail && failing <= t.fail_percent;
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "mean error %.3g, RMS %.3g, PSNR %.2f dB, max error %.3g at (%d, %d, ch %d); "
                  "%.3f %% of pixels over %.3g (allowed %.3g %%, hard fail %.3g)",
                  r.meanerror, r.rms_error, r.PSNR, r.maxerror, r.maxx, r.maxy, r.maxc, failing,
                  t.fail, t.fail_percent, t.hard_fail);
    out.report = buf;
    return out;
}

}  // namespace

CompareOutcome compare_files(const fs::path& a, const fs::path& b, const CompareThresholds& t) {
    OIIO::ImageBuf ba(a.string()), bb(b.string());
    return compare_bufs(ba, bb, t);
}

CompareOutcome compare_with_golden(const std::string& case_name, const std::string& ref_name,
                                   const fs::path& actual, const CompareThresholds& t) {
    const fs::path ref = golden_dir() / case_name / "ref" / ref_name;
    if (update_golden()) {
        fs::create_directories(ref.parent_path());
        fs::copy_file(actual, ref, fs::copy_options::overwrite_existing);
        CompareOutcome out;
        out.passed = out.updated = true;
        out.report = "updated reference " + ref.string();
        return out;
    }
    if (!fs::exists(ref)) {
        CompareOutcome out;
        out.report = "missing reference " + ref.string() + " (run the tests with --update-golden)";
        return out;
    }
    OIIO::ImageBuf ba(actual.string()), bb(ref.string());
    CompareOutcome out = compare_bufs(ba, bb, t);
    if (!out.passed) {
        const fs::path dir = output_dir(case_name);
        fs::copy_file(actual, dir / ("actual_" + ref_name), fs::copy_options::overwrite_existing);
        fs::copy_file(ref, dir / ("ref_" + ref_name), fs::copy_options::overwrite_existing);
        OIIO::ImageBuf diff = OIIO::ImageBufAlgo::absdiff(ba, bb);
        diff = OIIO::ImageBufAlgo::mul(diff, 10.0f);
        diff.write((dir / ("diff_" + fs::path(ref_name).stem().string() + ".png")).string());
        out.report += "; images written to " + dir.string();
    }
    return out;
}

}  // namespace sunshift::test
