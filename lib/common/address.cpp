#include "lib/common/address.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>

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

}  // namespace parapick::common
