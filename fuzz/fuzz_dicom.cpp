// DICOM import through GDCM: one slice file.
#include "core/io/dicom.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.dcm"), data, size);
    fuzz::expect_only_input_errors(
        [] { fuzz::check_volume(io::read_dicom({fuzz::path("in.dcm")}, "")); });
    return 0;
}
