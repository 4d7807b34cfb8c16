// Small-LUT fixture shared by the atmosphere tests.
#include "atmosphere/atmosphere_fixture.h"

#include <map>
#include <mutex>
#include <stdexcept>

#include <sunshift/atmosphere/cache.h>

#include "support/test_env.h"

namespace sunshift::test {

atmosphere::AtmosphereSettings small_atmosphere(int orders) {
    atmosphere::AtmosphereSettings s;
    s.scattering_orders = orders;
    s.transmittance_width = 128;
    s.transmittance_height = 32;
    s.scattering_r = 8;
    s.scattering_mu = 64;
    s.scattering_mu_s = 16;
    s.scattering_nu = 8;
    s.irradiance_width = 32;
    s.irradiance_height = 8;
    return s;
}

const atmosphere::AtmosphereLuts& small_luts(int orders) {
    static std::mutex mutex;
    static std::map<int, atmosphere::AtmosphereLuts> cache;
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(orders);
    if (it == cache.end()) {
        atmosphere::AtmosphereLuts luts;
        if (!atmosphere::build_luts(luts, small_atmosphere(orders), ExecContext()).is_ok())
            throw std::runtime_error("small LUT build failed");
        it = cache.emplace(orders, std::move(luts)).first;
    }
    return it->second;
}

const atmosphere::AtmosphereLuts& default_luts() {
    static std::mutex mutex;
    static atmosphere::AtmosphereLuts luts;
    static bool ready = false;
    std::lock_guard<std::mutex> lock(mutex);
    if (!ready) {
        const atmosphere::CacheSettings cache{output_dir("atmosphere-cache").string()};
        if (!atmosphere::get_luts(luts, atmosphere::AtmosphereSettings{}, cache, ExecContext()).is_ok())
            throw std::runtime_error("default LUT build failed");
        ready = true;
    }
    return luts;
}

}  // namespace sunshift::test
