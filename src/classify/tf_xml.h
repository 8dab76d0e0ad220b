// Transfer-function files: XML with a versioned root element (docs/transfer-function.md).
#pragma once

#include <string>

#include "classify/transfer_function.h"

namespace vvis {

constexpr int kTransferFunctionVersion = 1;

// Parses and validates; errors are InputError naming the file, the line and the element.
TransferFunction parse_transfer_function(const std::string& xml, const std::string& file);
TransferFunction load_transfer_function(const std::string& path);

// Writes numbers with enough digits that load(save(tf)) == tf exactly.
std::string transfer_function_to_xml(const TransferFunction& tf);
// Writes a temporary file and renames it onto path.
void save_transfer_function(const TransferFunction& tf, const std::string& path);

}  // namespace vvis
