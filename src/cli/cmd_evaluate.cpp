// `sunshift evaluate GT_DIR`: analyse every photo of a ground-truth folder and score the
// analysis against it (analysis/evaluate.h has the folder's layout): sky IoU, horizon roll
// and mid-height errors, cloud accuracy, per image and summarised (mean, median, p90, min,
// max), as text or --json. The analysis takes every option of `analyze`.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include <sunshift/analysis/analyze.h>
#include <sunshift/analysis/evaluate.h>
#include <sunshift/core/color.h>
#include <sunshift/io/image_io.h>

#include "analysis_options.h"
#include "args.h"
#include "commands.h"

namespace sunshift::cli {
namespace {
namespace fs = std::filesystem;

struct EvaluateOptions {
    CommonOptions common;
    std::string dir;
    AnalysisOptions analysis;
    bool json = false;
    int limit = 0;
};

// A ground-truth mask as its display-encoded grey in [0, 1]: the scores threshold it at 0.5,
// and a cloud mask's mid-grey (128) means "unscored" (analysis::scored_pixels).
Status read_mask(const fs::path& p, ImageF& mask, const ExecContext& ctx) {
    io::LoadedImage img;
    SUNSHIFT_RETURN_IF_ERROR(io::read_image(p.string(), img, {}, ctx));
    const bool display = img.info.transfer != io::Transfer::linear;
    mask = ImageF(img.rgb.width(), img.rgb.height(), 1);
    for (int y = 0; y < mask.height(); ++y)
        for (int x = 0; x < mask.width(); ++x) {
            const double l = luminance(img.rgb.pixel(x, y));
            mask.at(x, y, 0) = float(std::clamp(display ? linear_to_srgb(l) : l, 0.0, 1.0));
        }
    return Status::ok();
}

// label.csv: filename -> horizon line (slope, offset x height); other columns ignored.
Status read_labels(const fs::path& p, std::map<std::string, std::pair<double, double>>& out) {
    std::ifstream f(p);
    if (!f) return Status::bad_input(p.string() + ": cannot be read");
    std::string line;
    int n = 0;
    while (std::getline(f, line)) {
        ++n;
        std::stringstream ss(line);
        std::string name, slope, offset;
        if (!std::getline(ss, name, ',') || !std::getline(ss, slope, ',') || !std::getline(ss, offset, ','))
            return Status::bad_input(p.string() + ":" + std::to_string(n) + ": expected filename,slope,offset");
        if (n == 1 && name == "filename") continue;  // header
        try {
            out[name] = {std::stod(slope), std::stod(offset)};
        } catch (const std::exception&) {
            return Status::bad_input(p.string() + ":" + std::to_string(n) + ": slope and offset must be numbers");
        }
    }
    return Status::ok();
}

nlohmann::ordered_json summary_json(const analysis::Summary& s) {
    return {{"n", s.n}, {"mean", s.mean}, {"median", s.median}, {"p90", s.p90}, {"min", s.min}, {"max", s.max}};
}

int run_evaluate(EvaluateOptions& o) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    if (int rc = report(resolve_analysis(o.analysis))) return rc;
    const fs::path root(o.dir), images = root / "images";
    if (!fs::is_directory(images))
        return report(Status::bad_input(o.dir + ": no images/ folder (see `sunshift evaluate --help`)"));
    std::map<std::string, std::pair<double, double>> labels;
    if (fs::exists(root / "label.csv"))
        if (int rc = report(read_labels(root / "label.csv", labels))) return rc;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(images)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".JPG" || ext == ".PNG") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (o.limit > 0 && int(files.size()) > o.limit) files.resize(std::size_t(o.limit));
    if (files.empty()) return report(Status::bad_input(images.string() + ": no photos"));

    std::vector<analysis::ImageScore> scores;
    for (std::size_t k = 0; k < files.size(); ++k) {
        const fs::path& f = files[k];
        analysis::ImageScore sc;
        sc.name = f.filename().string();
        io::LoadedImage photo;
        if (int rc = report(io::read_image(f.string(), photo, o.analysis.read, ctx))) return rc;
        analysis::Scene scene;
        const auto t0 = std::chrono::steady_clock::now();
        if (int rc = report(analysis::analyze(photo.rgb, photo.info, o.analysis.settings, ctx, scene))) return rc;
        sc.analysis_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const std::string stem = f.stem().string();
        ImageF sky_truth;
        if (fs::exists(root / "masks_sky" / (stem + ".png"))) {
            if (int rc = report(read_mask(root / "masks_sky" / (stem + ".png"), sky_truth, ctx))) return rc;
            if (sky_truth.width() != scene.width || sky_truth.height() != scene.height)
                return report(Status::bad_input((root / "masks_sky" / (stem + ".png")).string() + ": not the photo's size"));
            sc.sky_iou = analysis::mask_iou(scene.sky_mask, sky_truth);
            bool all_sky = true;
            for (float v : sky_truth.data()) all_sky = all_sky && v > 0.5f;
            if (all_sky)
                for (float v : scene.sky_mask.data()) sc.sky_only_split = sc.sky_only_split || !(v > 0.5f);
        }
        if (auto it = labels.find(sc.name); it != labels.end()) {
            analysis::Line truth;
            truth.slope = it->second.first;
            truth.intercept_px = it->second.second * scene.height;
            sc.horizon = analysis::horizon_error(analysis::horizon_line(scene), truth, scene.width, scene.height);
        }
        if (fs::exists(root / "masks_cloud" / (stem + ".png"))) {
            ImageF cloud_truth;
            if (int rc = report(read_mask(root / "masks_cloud" / (stem + ".png"), cloud_truth, ctx))) return rc;
            if (cloud_truth.width() != scene.width || cloud_truth.height() != scene.height)
                return report(Status::bad_input((root / "masks_cloud" / (stem + ".png")).string() + ": not the photo's size"));
            sc.cloud_accuracy =
                analysis::mask_agreement(scene.cloud_binary, cloud_truth, analysis::scored_pixels(cloud_truth, sky_truth));
        }
        if (!o.common.quiet && !o.json) std::fprintf(stderr, "evaluate: %zu/%zu %s\n", k + 1, files.size(), sc.name.c_str());
        scores.push_back(sc);
    }

    std::vector<double> iou, roll, mid, offset, cloud, ms;
    int splits = 0;
    for (const auto& s : scores) {
        if (s.sky_iou) iou.push_back(*s.sky_iou);
        if (s.horizon) {
            roll.push_back(s.horizon->roll_deg);
            mid.push_back(s.horizon->mid_height);
            offset.push_back(s.horizon->mid_height_signed);
        }
        if (s.cloud_accuracy) cloud.push_back(*s.cloud_accuracy);
        ms.push_back(s.analysis_ms);
        splits += s.sky_only_split;
    }
    const auto opt = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(); };
    if (o.json) {
        nlohmann::ordered_json j;
        j["folder"] = o.dir;
        j["images"] = nlohmann::ordered_json::array();
        for (const auto& s : scores)
            j["images"].push_back({{"name", s.name},
                                   {"sky_iou", opt(s.sky_iou)},
                                   {"roll_error_deg", s.horizon ? nlohmann::ordered_json(s.horizon->roll_deg) : nullptr},
                                   {"mid_height_error", s.horizon ? nlohmann::ordered_json(s.horizon->mid_height) : nullptr},
                                   {"mid_height_offset", s.horizon ? nlohmann::ordered_json(s.horizon->mid_height_signed) : nullptr},
                                   {"cloud_accuracy", opt(s.cloud_accuracy)},
                                   {"sky_only_split", s.sky_only_split},
                                   {"analysis_ms", s.analysis_ms}});
        j["summary"] = {{"sky_iou", summary_json(analysis::summarise(iou))},
                        {"roll_error_deg", summary_json(analysis::summarise(roll))},
                        {"mid_height_error", summary_json(analysis::summarise(mid))},
                        {"mid_height_offset", summary_json(analysis::summarise(offset))},
                        {"cloud_accuracy", summary_json(analysis::summarise(cloud))},
                        {"analysis_ms", summary_json(analysis::summarise(ms))},
                        {"sky_only_split", splits}};
        std::printf("%s\n", j.dump(2).c_str());
        return kExitOk;
    }
    const auto cell = [](const std::optional<double>& v, const char* fmt) {
        char b[32];
        if (!v) return std::string("      -");
        std::snprintf(b, sizeof b, fmt, *v);
        return std::string(b);
    };
    std::printf("%-52s %7s %8s %8s %7s %8s\n", "image", "sky IoU", "roll err", "mid off", "cloud", "ms");
    for (const auto& s : scores) {
        std::optional<double> r, m;
        if (s.horizon) {
            r = s.horizon->roll_deg;
            m = 100.0 * s.horizon->mid_height_signed;
        }
        std::printf("%-52s %7s %8s %7s%% %7s %8.0f%s\n", s.name.substr(0, 52).c_str(), cell(s.sky_iou, "%7.3f").c_str(),
                    cell(r, "%8.2f").c_str(), cell(m, "%+7.2f").c_str(), cell(s.cloud_accuracy, "%7.3f").c_str(),
                    s.analysis_ms, s.sky_only_split ? "  (sky-only photo split)" : "");
    }
    const auto line = [](const char* what, const analysis::Summary& s, double k) {
        if (s.n == 0) return;
        std::printf("%-22s n %3d  mean %8.3f  median %8.3f  p90 %8.3f  min %8.3f  max %8.3f\n", what, s.n, k * s.mean,
                    k * s.median, k * s.p90, k * s.min, k * s.max);
    };
    line("sky IoU", analysis::summarise(iou), 1.0);
    line("roll error (deg)", analysis::summarise(roll), 1.0);
    line("mid-height error (%)", analysis::summarise(mid), 100.0);
    line("mid-height offset (%)", analysis::summarise(offset), 100.0);  // + = estimate below the truth
    line("cloud accuracy", analysis::summarise(cloud), 1.0);
    line("analysis (ms)", analysis::summarise(ms), 1.0);
    if (splits) std::printf("sky-only photos split into sky and ground: %d\n", splits);
    return kExitOk;
}

}  // namespace

RunFn add_evaluate_command(CLI::App& app) {
    auto o = std::make_shared<EvaluateOptions>();
    CLI::App* cmd = app.add_subcommand(
        "evaluate",
        "Score the analysis against a ground-truth folder: images/, masks_sky/ (255 = sky), masks_cloud/ "
        "(255 = cloud, 128 = unscored), label.csv (filename,slope,offset: horizon y = slope x + offset x height)");
    cmd->add_option("dir", o->dir, "Ground-truth folder")->required();
    cmd->add_flag("--json", o->json, "Print JSON instead of the table");
    cmd->add_option("--limit", o->limit, "Score only the first N photos (by name)");
    add_analysis_options(*cmd, o->analysis);
    add_common_options(*cmd, o->common);
    return [o] { return run_evaluate(*o); };
}

}  // namespace sunshift::cli
