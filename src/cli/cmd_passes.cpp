// `sunshift passes`: the passes of a relit frame in the order `render` runs them, with the
// paper section each implements, its inputs by how they vary (made once per photo by the
// plan, remade when the sun moves, other frame settings), what it writes and the layers it
// publishes with --aovs. Text or --json.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <sunshift/render/relight.h>

#include "args.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
    return s.empty() ? "-" : s;
}

int run_passes(bool json) {
    const std::vector<render::PassDescription> list = render::frame_passes();
    if (json) {
        nlohmann::ordered_json j = nlohmann::ordered_json::array();
        for (const auto& d : list)
            j.push_back({{"name", d.name},
                         {"paper", d.paper},
                         {"inputs", {{"photo", d.photo_inputs}, {"sun", d.sun_inputs}, {"settings", d.settings_inputs}}},
                         {"outputs", d.outputs},
                         {"layers", d.layers}});
        std::printf("%s\n", j.dump(2).c_str());
        return kExitOk;
    }
    int k = 1;
    for (const auto& d : list) {
        std::printf("%2d. %s  [%s]\n", k++, d.name.c_str(), d.paper.c_str());
        std::printf("      per photo: %s\n      per sun:   %s\n      settings:  %s\n", joined(d.photo_inputs).c_str(),
                    joined(d.sun_inputs).c_str(), joined(d.settings_inputs).c_str());
        std::printf("      writes:    %s\n", joined(d.outputs).c_str());
        if (!d.layers.empty()) std::printf("      layers:    %s\n", joined(d.layers).c_str());
    }
    return kExitOk;
}

}  // namespace

RunFn add_passes_command(CLI::App& app) {
    auto json = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand("passes", "List the passes of a relit frame, in the order render runs them");
    cmd->add_flag("--json", *json, "Print JSON instead of text");
    return [json] { return run_passes(*json); };
}

}  // namespace sunshift::cli
