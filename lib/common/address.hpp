// Network addresses as the cell file writes them. Pure; never resolves a name.
#pragma once

#include <string>

namespace parapick::common {

/// True for an IPv4 address in 127.0.0.0/8 (dotted quad only), the IPv6 address ::1, or the
/// literal "localhost"; false for every other text, names that merely start like one included.
bool is_loopback_address(const std::string& host);

}  // namespace parapick::common
