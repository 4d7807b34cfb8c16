// `sunshift sequence INPUT --frames A-B -o out/frame.####.png`: a time-lapse (paper 7.5) as
// independent, deterministic frame jobs. The sun follows keyframes (--key, --keys FILE) or a
// real solar day (--date --from --to --lat --lon, NREL SPA); the per-photo work (analysis,
// plan, tables, noise) is done once per run; each frame's file is written atomically with
// its frame number and the job's fingerprint in its metadata, so --resume skips exactly the
// frames a killed run completed. Farm tasks select their frames with --chunk K/N,
// --task-index I --task-count N or Slurm's array variables (include/sunshift/sequence/frames.h).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <sunshift/analysis/analyze.h>
#include <sunshift/io/image_io.h>
#include <sunshift/io/video.h>
#include <sunshift/render/relight.h>
#include <sunshift/sequence/frame_writer.h>
#include <sunshift/sequence/frames.h>
#include <sunshift/sequence/path.h>
#include <sunshift/sun/heading.h>
#include <sunshift/sun/spa.h>

#include "analysis_options.h"
#include "args.h"
#include "atmosphere_options.h"
#include "cloud_options.h"
#include "commands.h"
#include "lighting_options.h"

namespace sunshift::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct SequenceOptions {
    CommonOptions common;
    AtmosphereOptions atmosphere;
    CloudOptions clouds;
    LightingOptions lighting;
    AnalysisOptions analysis;
    bool analysis_given = false, threads_given = false;
    std::string input, output, frames;
    std::vector<std::string> keys;
    std::string keys_file, ease = "smooth";
    // A real solar day.
    std::string date, from, to, tz = "+00:00";
    double lat = std::numeric_limits<double>::quiet_NaN(), lon = std::numeric_limits<double>::quiet_NaN();
    double heading = std::numeric_limits<double>::quiet_NaN();
    std::string capture_time, capture_tz;  ///< the photo's capture instant (else EXIF + --capture-tz)
    // Selection.
    std::string chunk;
    int task_index = -1, task_count = 0;
    bool resume = false;
    std::string wind_per_frame;
    bool no_transfer = false;
    std::string scale = "1";
    std::string video;  ///< --video OUT: encode the whole range once it is complete
    io::VideoSettings video_settings;
    std::string fingerprint;  ///< of every option that changes a frame's bytes
    render::RelightSettings relight;
};

// FNV-1a, 64 bits: a stable fingerprint of the job's options (same flags -> same value on
// every machine and build).
std::string fnv1a(const std::string& s) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

// Whether `path` is frame `frame` of this job, complete: it decodes whole and its metadata
// names the job and the frame. A truncated or foreign file is rendered again.
bool frame_complete(const std::string& path, int frame, const std::string& job, const ExecContext& ctx) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return false;
    io::LoadedImage img;
    if (!io::read_image(path, img, {}, ctx).is_ok()) return false;
    const auto& m = img.info.sunshift;
    const auto f = m.find("frame"), j = m.find("sequence_job"), d = m.find("sequence_done");
    return f != m.end() && j != m.end() && d != m.end() && f->second == std::to_string(frame) && j->second == job &&
           d->second == "1";
}

int env_int(const char* name, int fallback) {
    const char* v = std::getenv(name);
    if (!v || !*v) return fallback;
    char* end = nullptr;
    const long x = std::strtol(v, &end, 10);
    return (end && *end == '\0') ? int(x) : fallback;
}

class Progress {
public:
    Progress(int total, bool quiet) : m_total(total), m_quiet(quiet), m_tty(::isatty(STDERR_FILENO)) {}
    void frame(int done, int frame, double seconds, const char* what) {
        if (m_quiet) return;
        const double elapsed = std::chrono::duration<double>(Clock::now() - m_start).count();
        const double rate = done / std::max(elapsed, 1e-9);
        if (m_tty) {
            const int width = 30, filled = m_total ? width * done / m_total : width;
            std::fprintf(stderr, "\r[%s%s] %d/%d frames, %.2f frames/s, ETA %.0f s   ", std::string(filled, '#').c_str(),
                         std::string(width - filled, ' ').c_str(), done, m_total, rate,
                         rate > 0 ? (m_total - done) / rate : 0.0);
            if (done == m_total) std::fprintf(stderr, "\n");
        } else {
            std::fprintf(stderr, "sequence: frame %d %s (%d/%d) in %.2f s\n", frame, what, done, m_total, seconds);
        }
        std::fflush(stderr);
    }

private:
    int m_total;
    bool m_quiet, m_tty;
    Clock::time_point m_start = Clock::now();
};

int run_sequence(SequenceOptions& o) {
    // Under Slurm the thread count is the task's CPUs unless --threads says otherwise.
    if (!o.threads_given) o.common.exec.threads = env_int("SLURM_CPUS_PER_TASK", o.common.exec.threads);
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;

    // Which frames: the range, then this task's share.
    sequence::FrameRange range;
    if (int rc = report(sequence::parse_frame_range(o.frames, range))) return rc;
    std::vector<int> frames = sequence::frames_of(range);
    const int slurm_task = env_int("SLURM_ARRAY_TASK_ID", -1);
    if (!o.chunk.empty() && o.task_count > 0)
        return report(Status::invalid_argument("use one of --chunk and --task-index/--task-count"));
    if (!o.chunk.empty()) {
        int k = 0, n = 0;
        char tail = 0;
        if (std::sscanf(o.chunk.c_str(), "%d/%d%c", &k, &n, &tail) != 2)
            return report(Status::invalid_argument("--chunk takes K/N, e.g. 3/8"));
        if (int rc = report(sequence::chunk_of(frames, k, n, frames))) return rc;
    } else if (o.task_count > 0 || o.task_index >= 0) {
        if (o.task_count < 1 || o.task_index < 0 || o.task_index >= o.task_count)
            return report(Status::invalid_argument("--task-index I needs --task-count N with 0 <= I < N"));
        if (int rc = report(sequence::chunk_of(frames, o.task_index + 1, o.task_count, frames))) return rc;
    } else if (slurm_task >= 0) {
        frames = sequence::array_task_frames(frames, slurm_task, env_int("SLURM_ARRAY_TASK_STEP", 1));
    }
    std::string probe;
    if (int rc = report(sequence::frame_path(o.output, range.first, probe))) return rc;
    {
        // The frames' folder is made for them (a render writes one file and refuses a missing
        // folder, which catches typos; a sequence fills a folder of its own).
        const fs::path dir = fs::path(probe).parent_path();
        std::error_code ec;
        if (!dir.empty()) fs::create_directories(dir, ec);
        if (ec) return report(Status::io_error(dir.string() + ": cannot create the frames' folder: " + ec.message()));
    }
    if (int rc = report(io::check_output_path(probe))) return rc;

    // The path of the sun.
    const bool solar = !o.date.empty();
    sequence::SunPath path;
    if (int rc = report(sequence::parse_ease(o.ease, path.ease))) return rc;
    if (solar) {
        if (!o.keys.empty() || !o.keys_file.empty())
            return report(Status::invalid_argument("use keyframes (--key, --keys) or a solar day (--date), not both"));
        if (o.from.empty() || o.to.empty())
            return report(Status::invalid_argument("a solar day needs --date, --from and --to (and the place)"));
    } else {
        if (!o.keys_file.empty())
            if (int rc = report(sequence::load_path_json(o.keys_file, path))) return rc;
        for (const std::string& k : o.keys) {
            sequence::SunKey key;
            if (int rc = report(sequence::parse_key(k, key))) return rc;
            path.keys.push_back(key);
        }
        if (int rc = report(sequence::validate(path))) return rc;
    }
    sun::CivilTime t_from, t_to;
    sun::Observer observer;
    if (solar) {
        if (int rc = report(sun::parse_iso8601(o.date + "T" + o.from + o.tz, t_from))) return rc;
        if (int rc = report(sun::parse_iso8601(o.date + "T" + o.to + o.tz, t_to))) return rc;
    }
    double wind[2] = {0, 0};
    if (!o.wind_per_frame.empty() && !parse_numbers(o.wind_per_frame, 2, wind))
        return report(Status::invalid_argument("--wind-per-frame takes X,Y in metres"));

    render::RelightSettings& rs = o.relight;
    rs.transfer.enabled = !o.no_transfer;
    rs.quality.scale = (o.scale == "0.5" || o.scale == "2") ? 2 : (o.scale == "0.25" || o.scale == "4") ? 4 : 1;
    if (int rc = report(resolve_lighting(o.lighting, rs.lighting))) return rc;
    if (int rc = report(render::validate(rs))) return rc;

    // Per-photo work, once per run.
    const Clock::time_point t_photo = Clock::now();
    StageTimings timings;
    analysis::Scene scene;
    io::LoadedImage photo;
    const bool bundle = fs::is_directory(o.input);
    if (bundle && o.analysis_given)
        return report(Status::invalid_argument("analysis options apply to a photo input, not to a scene bundle"));
    if (bundle) {
        if (int rc = report(analysis::load_scene(o.input, scene, true, ctx))) return rc;
        if (int rc = report(io::read_image(analysis::resolve_photo_path(o.input, scene), photo, {}, ctx))) return rc;
    } else {
        if (int rc = report(resolve_analysis(o.analysis))) return rc;
        if (int rc = report(io::read_image(o.input, photo, o.analysis.read, ctx))) return rc;
        if (int rc = report(analysis::analyze(photo.rgb, photo.info, o.analysis.settings, ctx, scene))) return rc;
    }
    o.fingerprint = fnv1a(o.fingerprint + "|photo " + scene.photo_hash);  // a changed photo is another job
    if (solar) {
        // The place: --lat/--lon, else the photo's GPS.
        if (std::isnan(o.lat) != std::isnan(o.lon))
            return report(Status::invalid_argument("--lat and --lon go together"));
        if (std::isnan(o.lat) && !photo.info.gps)
            return report(Status::invalid_argument("a solar day needs the place: --lat and --lon (the photo has no GPS)"));
        observer.latitude_deg = std::isnan(o.lat) ? photo.info.gps->latitude_deg : o.lat;
        observer.longitude_deg = std::isnan(o.lon) ? photo.info.gps->longitude_deg : o.lon;
        if (std::isnan(o.lat) && photo.info.gps->altitude_m) observer.elevation_m = *photo.info.gps->altitude_m;
        // The heading: --heading, else calibrated from the photo's sun at its capture time.
        if (std::isnan(o.heading)) {
            sun::CivilTime capture;
            if (!o.capture_time.empty()) {
                if (int rc = report(sun::parse_iso8601(o.capture_time, capture))) return rc;
            } else if (photo.info.datetime_original.empty()) {
                return report(Status::invalid_argument(
                    "a solar day needs the camera's heading: --heading DEG, or the capture time (--capture-time, or "
                    "EXIF DateTimeOriginal, which this photo lacks) with the photo's sun"));
            } else if (o.capture_tz.empty() && photo.info.offset_time_original.empty()) {
                return report(Status::invalid_argument("EXIF DateTimeOriginal (" + photo.info.datetime_original +
                                                       ") has no zone: give its UTC offset with --capture-tz +HH:MM"));
            } else if (int rc = report(sun::parse_exif_time(
                           photo.info.datetime_original,
                           o.capture_tz.empty() ? photo.info.offset_time_original : o.capture_tz, capture))) {
                return rc;
            }
            sun::SolarPosition at;
            if (int rc = report(sun::calibrate_heading(scene, capture, observer, o.heading, &at))) return rc;
            if (!o.common.quiet)
                std::fprintf(stderr, "sequence: camera heading %.2f deg (the photo's sun at SPA's azimuth %.2f, "
                                     "elevation %.2f at capture)\n", o.heading, at.azimuth_deg, at.elevation_deg);
        }
    }
    atmosphere::AtmosphereLuts luts;
    if (int rc = report(load_atmosphere(o.atmosphere, o.common.quiet, ctx, luts))) return rc;
    const atmosphere::Sky sky(luts);
    render::CloudResources clouds;
    if (int rc = report(resolve_clouds(o.clouds, o.atmosphere, photo.rgb.width(), photo.rgb.height(), ctx, rs.clouds,
                                       clouds)))
        return rc;
    const double wind0[2] = {rs.clouds.volume.wind_x_m, rs.clouds.volume.wind_y_m};
    const auto settings_of = [&](int f) {
        render::RelightSettings s = rs;
        if (solar) {
            // The frame's instant: linear in the frame number between --from and --to.
            const double u = range.last > range.first ? double(f - range.first) / double(range.last - range.first) : 0.0;
            sun::CivilTime t = t_from;
            const double minutes0 = t_from.hour * 60.0 + t_from.minute + t_from.second / 60.0;
            const double minutes1 = t_to.hour * 60.0 + t_to.minute + t_to.second / 60.0;
            const double m = minutes0 + u * (minutes1 - minutes0);
            t.hour = int(m / 60.0);
            t.minute = int(m - t.hour * 60.0);
            t.second = (m - t.hour * 60.0 - t.minute) * 60.0;
            sun::SolarPosition p;
            (void)sun::solar_position(t, observer, std::numeric_limits<double>::quiet_NaN(), 0.0, p);
            s.sun.placement = render::SunPlacement::angles;
            s.sun.elevation_deg = p.elevation_deg;
            s.sun.azimuth_deg = std::remainder(p.azimuth_deg - o.heading, 360.0);
        } else {
            s.sun = sequence::sun_at(path, f, rs.sun);
        }
        s.clouds.frame = std::uint32_t(f);
        s.clouds.volume.wind_x_m = wind0[0] + f * wind[0];
        s.clouds.volume.wind_y_m = wind0[1] + f * wind[1];
        return s;
    };
    // A plan depends on the cloud layer only with shadows or shafts: with wind per frame it is
    // remade per frame then (the plan's lighting part, about 0.1 s at 1210 x 907).
    const bool replan = (wind[0] != 0 || wind[1] != 0) && (rs.lighting.shadows || rs.lighting.shafts);
    render::RelightPlan plan;
    if (!frames.empty())
        if (int rc = report(render::make_plan(photo.rgb, scene, sky, settings_of(frames.front()), ctx, plan, &timings,
                                              &clouds)))
            return rc;
    const double per_photo_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_photo).count();

    if (frames.empty()) {
        if (!o.common.quiet) std::fprintf(stderr, "sequence: no frames for this task\n");
        return kExitOk;
    }
    Progress progress(int(frames.size()), o.common.quiet);
    int written = 0, skipped = 0, done = 0;
    std::vector<std::pair<int, std::string>> failed;
    const auto record = [&](int f, const Status& st, Clock::time_point t0) {
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        if (st.is_ok()) {
            ++written;
            progress.frame(++done, f, seconds, "written");
        } else {
            failed.emplace_back(f, st.message());
            std::fprintf(stderr, "sunshift: error: frame %d: %s\n", f, st.message().c_str());
            progress.frame(++done, f, seconds, "FAILED");
        }
    };
    // Frame N is written while frame N + 1 renders (sequence/frame_writer.h): two Frames take
    // turns, the one being written is never rendered into.
    sequence::FrameWriter writer(ctx);
    Clock::time_point pending_t0;
    const auto finish = [&](const std::optional<sequence::WriteOutcome>& w) {
        if (w) record(w->frame, w->status, pending_t0);
    };
    render::Frame buffers[2];  // their buffers are reused from frame to frame
    int slot = 0;
    const Clock::time_point t_all = Clock::now();
    for (int f : frames) {
        std::string out;
        (void)sequence::frame_path(o.output, f, out);
        const Clock::time_point t0 = Clock::now();
        if (o.resume && frame_complete(out, f, o.fingerprint, ctx)) {
            finish(writer.wait());
            ++skipped;
            progress.frame(++done, f, 0.0, "complete already");
            continue;
        }
        render::Frame& frame = buffers[slot];
        const render::RelightSettings s = settings_of(f);
        Status st = Status::ok();
        if (replan) st = render::make_plan(photo.rgb, scene, sky, s, ctx, plan, nullptr, &clouds);
        if (st.is_ok()) st = render::relight(plan, s, ctx, frame);
        if (!st.is_ok()) {
            finish(writer.wait());
            record(f, st, t0);
            continue;
        }
        io::WriteSettings ws;
        ws.exr_type = io::ExrType::half;
        ws.png_level = 1;  // encoding bounds a sequence's rate (io/settings.h)
        ws.png_fast = true;
        ws.metadata = {{"frame", std::to_string(f)},
                       {"sequence_job", o.fingerprint},
                       {"sequence_done", "1"},
                       {"input", fs::path(o.input).filename().string()},
                       {"sun_elevation_deg", std::to_string(frame.sun_elevation_deg)},
                       {"sun_azimuth_deg", std::to_string(frame.sun_azimuth_deg)}};
        io::OutputFormat format;
        (void)io::output_format_for(out, format);
        finish(writer.write(f, out, format == io::OutputFormat::exr ? frame.hdr : frame.image, ws));
        pending_t0 = t0;
        slot ^= 1;
    }
    finish(writer.wait());
    const double all_s = std::chrono::duration<double>(Clock::now() - t_all).count();
    if (!o.common.quiet || !failed.empty())
        std::printf("sequence: %d frames: %d written, %d complete already, %d failed; %.2f frames/s (per-photo work "
                    "(analysis, tables, plan) %.0f ms once)\n",
                    int(frames.size()), written, skipped, int(failed.size()),
                    written > 0 ? written / std::max(all_s, 1e-9) : 0.0, per_photo_ms);
    if (failed.empty() && !o.video.empty()) {
        // The video needs every frame of the range: a farm task with its share only leaves it
        // to `sunshift encode` after the array (examples/slurm).
        std::vector<std::string> files;
        bool all = true;
        for (int f : sequence::frames_of(range)) {
            std::string p;
            (void)sequence::frame_path(o.output, f, p);
            all = all && fs::exists(p);
            files.push_back(p);
        }
        if (!all) {
            std::fprintf(stderr, "sequence: --video skipped: frames of %s are missing (run sunshift encode when all "
                                 "are done)\n", o.frames.c_str());
        } else {
            std::string codec;
            if (int rc = report(io::encode_video(files, o.video, o.video_settings, ctx, &codec))) return rc;
            if (!o.common.quiet)
                std::printf("wrote %s (%d frames, %s, %g frames/s)\n", o.video.c_str(), int(files.size()), codec.c_str(),
                            o.video_settings.fps);
        }
    }
    if (!failed.empty()) {
        std::string list;
        for (const auto& [f, msg] : failed) list += (list.empty() ? "" : " ") + std::to_string(f);
        std::fprintf(stderr, "sunshift: error: %d frames failed: %s\n", int(failed.size()), list.c_str());
        return kExitBadInput;
    }
    return kExitOk;
}

}  // namespace

RunFn add_sequence_command(CLI::App& app) {
    auto o = std::make_shared<SequenceOptions>();
    CLI::App* cmd = app.add_subcommand("sequence", "Render a time-lapse: the sun along a path, frame by frame");
    cmd->add_option("input", o->input, "A photo (analysed once) or a scene bundle folder")->required();
    cmd->add_option("-o,--output", o->output, "Frame files: a pattern with a run of # or %04d (frame.####.png)")
        ->required();
    cmd->add_option("--frames", o->frames, "Frames to render: N, A-B or A-B:STEP")->required();
    cmd->add_option("--key", o->keys, "A sun key: FRAME:ELEVATION,AZIMUTH or FRAME:px:X,Y (two or more)");
    cmd->add_option("--keys", o->keys_file, "Sun keys from a JSON file ({\"ease\": ..., \"keys\": [...]})");
    cmd->add_option("--ease", o->ease, "Between keys: linear or smooth")->capture_default_str();
    cmd->add_option("--date", o->date, "A real solar day: the date YYYY-MM-DD (with --from --to --lat --lon)");
    cmd->add_option("--from", o->from, "First frame's local time HH:MM[:SS]");
    cmd->add_option("--to", o->to, "Last frame's local time HH:MM[:SS]");
    cmd->add_option("--tz", o->tz, "The times' UTC offset, +HH:MM")->capture_default_str();
    cmd->add_option("--lat", o->lat, "Latitude of the place, degrees north")->check(CLI::Range(-90.0, 90.0));
    cmd->add_option("--lon", o->lon, "Longitude of the place, degrees east")->check(CLI::Range(-180.0, 180.0));
    cmd->add_option("--heading", o->heading,
                    "Compass azimuth of the camera's view direction, degrees (default: from the photo's sun at its "
                    "capture time)");
    cmd->add_option("--capture-time", o->capture_time, "The photo's capture time, ISO 8601 with zone (default: EXIF)");
    cmd->add_option("--capture-tz", o->capture_tz, "UTC offset of the EXIF capture time, +HH:MM (default: EXIF OffsetTimeOriginal)");
    cmd->add_option("--chunk", o->chunk, "Render chunk K of N of the frames (a farm task)");
    cmd->add_option("--task-index", o->task_index, "This task's index, 0-based (with --task-count)");
    cmd->add_option("--task-count", o->task_count, "Number of tasks the frames are split into");
    cmd->add_flag("--resume", o->resume, "Skip frames whose complete file of this job exists");
    cmd->add_option("--video", o->video, "Also encode the frames into this video (.mp4) when all are there");
    cmd->add_option("--fps", o->video_settings.fps, "The video's frames per second")->capture_default_str();
    cmd->add_option("--codec", o->video_settings.codec, "auto (H.264, else MPEG-4), h264 or mpeg4")
        ->capture_default_str();
    cmd->add_option("--wind-per-frame", o->wind_per_frame, "The clouds' drift per frame X,Y in metres");
    cmd->add_option("--sun-size", o->relight.sun.size, "Sun disc size scale")->capture_default_str();
    cmd->add_flag("--no-transfer", o->no_transfer, "No colour transfer");
    cmd->add_option("--exposure", o->relight.tone_map.exposure_ev, "Exposure change, stops")->capture_default_str();
    cmd->add_option("--scale", o->scale, "Frame resolution: 1, 0.5 or 0.25")
        ->capture_default_str()
        ->check(CLI::IsMember({"1", "0.5", "0.25", "2", "4"}));
    add_analysis_options(*cmd, o->analysis);
    add_cloud_options(*cmd, o->clouds, o->relight.clouds);
    add_lighting_options(*cmd, o->lighting, o->relight.lighting);
    add_atmosphere_options(*cmd, o->atmosphere);
    add_common_options(*cmd, o->common);
    return [o, cmd] {
        o->analysis_given = analysis_options_given(*cmd);
        o->threads_given = cmd->count("--threads") > 0;
        // The fingerprint: every option that changes a frame's bytes, by name and value (not
        // the frame selection, the output, threads or tiles, progress or resume).
        static const std::set<std::string> ignore = {"--frames", "--chunk", "--task-index", "--task-count",
                                                     "--resume", "--threads", "--tile-size", "--quiet",
                                                     "--verbose", "--cache-dir", "--output", "--video",
                                                     "--fps", "--codec"};
        // An option given at its default value counts as not given (the same job as without
        // it), so only values other than the defaults enter.
        std::string desc = fs::path(o->input).filename().string();
        for (const CLI::Option* opt : cmd->get_options()) {
            bool skip = opt->count() == 0;
            for (const std::string& n : opt->get_lnames()) skip = skip || ignore.count("--" + n) > 0 || n == "help";
            if (skip) continue;
            const std::vector<std::string>& values = opt->results();
            if (values.size() == 1 && !opt->get_default_str().empty() && values[0] == opt->get_default_str()) continue;
            desc += "|" + opt->get_name();
            for (const std::string& r : values) desc += "=" + r;
        }
        o->fingerprint = fnv1a(desc);
        return run_sequence(*o);
    };
}

RunFn add_encode_command(CLI::App& app) {
    struct Options {
        std::string pattern, output, frames;
        io::VideoSettings video;
        CommonOptions common;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand("encode", "Encode frames (a pattern of # or %04d) into a video");
    cmd->add_option("frames_pattern", o->pattern, "Frame files: out/frame.####.png")->required();
    cmd->add_option("output", o->output, "The video: .mp4, .mov, .mkv or .avi")->required();
    cmd->add_option("--frames", o->frames, "Frames A-B[:STEP] (default: every one found from 0 or 1 on)");
    cmd->add_option("--fps", o->video.fps, "Frames per second")->capture_default_str();
    cmd->add_option("--codec", o->video.codec, "auto (H.264, else MPEG-4), h264 or mpeg4")->capture_default_str();
    add_common_options(*cmd, o->common);
    return [o]() -> int {
        ExecContext ctx;
        if (int rc = report(make_context(o->common, ctx))) return rc;
        std::vector<std::string> files;
        std::string p;
        if (int rc = report(sequence::frame_path(o->pattern, 0, p))) return rc;
        if (!o->frames.empty()) {
            sequence::FrameRange range;
            if (int rc = report(sequence::parse_frame_range(o->frames, range))) return rc;
            for (int f : sequence::frames_of(range)) {
                (void)sequence::frame_path(o->pattern, f, p);
                if (!fs::exists(p)) return report(Status::bad_input(p + ": frame " + std::to_string(f) + " is missing"));
                files.push_back(p);
            }
        } else {
            int f = 0;
            (void)sequence::frame_path(o->pattern, f, p);
            if (!fs::exists(p)) f = 1;
            for (;; ++f) {
                (void)sequence::frame_path(o->pattern, f, p);
                if (!fs::exists(p)) break;
                files.push_back(p);
            }
            if (files.empty()) return report(Status::bad_input(o->pattern + ": no frames found (from 0 or 1 on)"));
        }
        std::string codec;
        if (int rc = report(io::encode_video(files, o->output, o->video, ctx, &codec))) return rc;
        if (!o->common.quiet)
            std::printf("wrote %s (%d frames, %s, %g frames/s)\n", o->output.c_str(), int(files.size()), codec.c_str(),
                        o->video.fps);
        return kExitOk;
    };
}

}  // namespace sunshift::cli
