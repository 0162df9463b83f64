#include "lib/common/address.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <charconv>

namespace parapick::common {

bool is_loopback_address(const std::string& host) {
  if (host == "localhost") return true;
  // inet_pton takes the dotted quad only (no "0x7f000001", no "127.1"), which is what we want.
  in_addr v4{};
  if (::inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (::inet_pton(AF_INET6, host.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;
}

std::optional<ListenAddress> parse_listen_address(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  std::string host = text.substr(0, colon);
  const std::string port = text.substr(colon + 1);
  int p = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || p < 1 || p > 65535)
    return std::nullopt;
  in_addr v4{};
  in6_addr v6{};
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
    if (::inet_pton(AF_INET6, host.c_str(), &v6) != 1 || IN6_IS_ADDR_UNSPECIFIED(&v6))
      return std::nullopt;
  } else if (::inet_pton(AF_INET, host.c_str(), &v4) != 1 || v4.s_addr == htonl(INADDR_ANY)) {
    return std::nullopt;
  }
  return ListenAddress{host, p};
}

}  // namespace parapick::common
