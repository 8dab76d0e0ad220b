// VolPack .den: a 62-byte binary header and uint8 densities.
#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.den"), data, size);
    fuzz::expect_only_input_errors([] { fuzz::check_volume(io::read_den(fuzz::path("in.den"))); });
    return 0;
}
