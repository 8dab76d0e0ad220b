// Transfer-function XML. Besides "no crash, only InputError", whatever parses must be
// written back (transfer_function_to_xml) as XML that parses to the same function.
#include <cstdlib>

#include "classify/tf_xml.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace vvis;
    const std::string xml(reinterpret_cast<const char*>(data), size);
    fuzz::expect_only_input_errors([&] {
        const TransferFunction tf = parse_transfer_function(xml, "fuzz.xml");
        const std::string written = transfer_function_to_xml(tf);
        TransferFunction back;
        try {
            back = parse_transfer_function(written, "written.xml");
        } catch (const InputError& e) {
            std::fprintf(stderr, "finding: a parsed TF does not read back: %s\n", e.what());
            std::abort();
        }
        if (transfer_function_to_xml(back) != written) {
            std::fprintf(stderr, "finding: a TF changes in a write/read round trip\n");
            std::abort();
        }
    });
    return 0;
}
