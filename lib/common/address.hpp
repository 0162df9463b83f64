// Network addresses as the cell file writes them. Pure; never resolves a name.
#pragma once

#include <optional>
#include <string>

namespace parapick::common {

/// True for an IPv4 address in 127.0.0.0/8 (dotted quad only), the IPv6 address ::1, or the
/// literal "localhost"; false for every other text, names that merely start like one included.
bool is_loopback_address(const std::string& host);

/// An address to listen on, as the cell file writes it (metrics.listen).
struct ListenAddress {
  std::string host;  ///< the address without brackets: "127.0.0.1", "::1"
  int port = 0;      ///< 1 .. 65535
};
/// "A.B.C.D:PORT" (a dotted quad, as inet_pton reads it) or "[IPv6]:PORT"; std::nullopt for
/// anything else: a name (never resolved, so never a surprise address), a bare port or an empty
/// host, 0.0.0.0 or [::] (each would listen on every interface), port 0 or above 65535, spaces.
std::optional<ListenAddress> parse_listen_address(const std::string& text);

}  // namespace parapick::common
