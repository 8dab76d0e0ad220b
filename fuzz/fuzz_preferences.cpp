// The viewer's preferences file (~/.vis.conf). load_preferences never throws: whatever the
// file holds gives warnings and defaults. What it returns must be written back
// (preferences_to_text) as a file that loads without a warning to the same preferences.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "app/preferences.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    const std::string file = fuzz::path("vis.conf");
    fuzz::write_file(file, data, size);
    std::vector<std::string> warnings;
    app::Preferences p;
    try {
        p = app::load_preferences(file, &warnings);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "finding: load_preferences threw: %s\n", e.what());
        std::abort();
    }
    const std::string written = app::preferences_to_text(p);
    fuzz::write_file(file, reinterpret_cast<const uint8_t*>(written.data()), written.size());
    std::vector<std::string> again_warnings;
    const app::Preferences back = app::load_preferences(file, &again_warnings);
    if (!again_warnings.empty()) {
        std::fprintf(stderr, "finding: written preferences warn on loading: %s\n",
                     again_warnings.front().c_str());
        std::abort();
    }
    if (app::preferences_to_text(back) != written) {
        std::fprintf(stderr, "finding: preferences change in a write/load round trip\n");
        std::abort();
    }
    return 0;
}
