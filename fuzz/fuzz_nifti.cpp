// NIfTI-1: one file, plain or gzip-compressed (the reader tells them by the gzip magic).
#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.nii"), data, size);
    fuzz::expect_only_input_errors(
        [] { fuzz::check_volume(io::read_nifti(fuzz::path("in.nii"))); });
    return 0;
}
