// .dat header + raw file: the input up to its first NUL is the header (in.dat), the rest
// the raw file data.raw that seeds name in ObjectFileName.
#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    const fuzz::Split s = fuzz::split_at_nul(data, size);
    fuzz::write_file(fuzz::path("in.dat"), s.header, s.header_size);
    fuzz::write_file(fuzz::path("data.raw"), s.data, s.data_size);
    fuzz::expect_only_input_errors([] { fuzz::check_volume(io::read_dat(fuzz::path("in.dat"))); });
    return 0;
}
