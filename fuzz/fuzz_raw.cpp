// Headerless raw: the input's first line is the --raw description ("WxHxD:type:endian"),
// the rest the file's bytes.
#include <cstring>

#include "core/io/formats.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    const void* nl = std::memchr(data, '\n', size);
    const size_t n = nl ? size_t(static_cast<const uint8_t*>(nl) - data) : size;
    const std::string description(reinterpret_cast<const char*>(data), n);
    const size_t rest = nl ? size - n - 1 : 0;
    fuzz::write_file(fuzz::path("in.raw"), data + (size - rest), rest);
    fuzz::expect_only_input_errors(
        [&] { fuzz::check_volume(io::read_raw(fuzz::path("in.raw"), description)); });
    return 0;
}
