// PVM / PVM2 / PVM3 volumes, raw or DDS-compressed, and the DDS decoder on its own.
#include "core/io/formats.h"
#include "core/io/pvm.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    fuzz::write_file(fuzz::path("in.pvm"), data, size);
    fuzz::expect_only_input_errors([] { fuzz::check_volume(io::read_pvm(fuzz::path("in.pvm"))); });
    fuzz::expect_only_input_errors([&] { (void)io::dds_decode(data, size, 1 << 24, "dds"); });
    return 0;
}
