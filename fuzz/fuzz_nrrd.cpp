// NRRD, both layouts from one input: the whole input as an attached .nrrd, and the input
// split at its first NUL as a detached .nhdr header plus the data file data.raw (seeds say
// "data file: data.raw"; a gzip-encoded one reads the same bytes as gzip).
#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.nrrd"), data, size);
    fuzz::expect_only_input_errors(
        [] { fuzz::check_volume(io::read_nrrd(fuzz::path("in.nrrd"))); });

    const fuzz::Split s = fuzz::split_at_nul(data, size);
    if (s.data_size == 0) return 0;
    fuzz::write_file(fuzz::path("in.nhdr"), s.header, s.header_size);
    fuzz::write_file(fuzz::path("data.raw"), s.data, s.data_size);
    fuzz::expect_only_input_errors(
        [] { fuzz::check_volume(io::read_nrrd(fuzz::path("in.nhdr"))); });
    return 0;
}
