// Loopback by address: what a dry run may talk to, decided without resolving any name.
#include "lib/common/address.hpp"

#include <gtest/gtest.h>

namespace parapick::common {
namespace {

TEST(LoopbackAddress, OnlyLoopbackAddressesAndTheLiteralLocalhost) {
  for (const char* yes :
       {"127.0.0.1", "127.1.2.3", "127.255.255.255", "::1", "0:0:0:0:0:0:0:1", "localhost"})
    EXPECT_TRUE(is_loopback_address(yes)) << yes;
  for (const char* no :
       {"127.example.invalid", "127.0.0.1.example.com", "localhost.example", "LOCALHOST.",
        "128.0.0.1", "126.255.255.255", "192.168.0.1", "10.0.0.1", "::2", "::ffff:127.0.0.1",
        "0x7f000001", "127.1", "2130706433", "", " 127.0.0.1", "127.0.0.1 ", "127.0.0.256"})
    EXPECT_FALSE(is_loopback_address(no)) << no;
}

}  // namespace
}  // namespace parapick::common
