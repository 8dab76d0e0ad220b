// TIFF import through libtiff: one single- or multi-page file.
#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.tif"), data, size);
    fuzz::expect_only_input_errors(
        [] { fuzz::check_volume(io::read_tiff_series({fuzz::path("in.tif")}, Spacing{})); });
    return 0;
}
