// AVS .fld: header and voxels in one file.
#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.fld"), data, size);
    fuzz::expect_only_input_errors([] { fuzz::check_volume(io::read_fld(fuzz::path("in.fld"))); });
    return 0;
}
