// MetaImage, both layouts from one input: the whole input as .mha (ElementDataFile LOCAL),
// and the input split at its first NUL as a .mhd header plus data.raw (seeds name it).
#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.mha"), data, size);
    fuzz::expect_only_input_errors(
        [] { fuzz::check_volume(io::read_metaimage(fuzz::path("in.mha"))); });

    const fuzz::Split s = fuzz::split_at_nul(data, size);
    if (s.data_size == 0) return 0;
    fuzz::write_file(fuzz::path("in.mhd"), s.header, s.header_size);
    fuzz::write_file(fuzz::path("data.raw"), s.data, s.data_size);
    fuzz::expect_only_input_errors(
        [] { fuzz::check_volume(io::read_metaimage(fuzz::path("in.mhd"))); });
    return 0;
}
