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

TEST(ListenAddress, AnAddressAndAPortNeverANameOrABarePort) {
  const auto v4 = parse_listen_address("127.0.0.1:9464");
  ASSERT_TRUE(v4);
  EXPECT_EQ(v4->host, "127.0.0.1");
  EXPECT_EQ(v4->port, 9464);
  const auto v6 = parse_listen_address("[::1]:1");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->port, 1);
  EXPECT_TRUE(parse_listen_address("192.168.10.7:65535"));
  const char* const refused[] = {"9464",
                                 ":9464",
                                 "localhost:9464",
                                 "metrics.example:9464",
                                 "127.0.0.1",
                                 "127.0.0.1:",
                                 "127.0.0.1:0",
                                 "127.0.0.1:65536",
                                 "127.0.0.1:94x",
                                 "127.0.0.1: 9464",
                                 " 127.0.0.1:9464",
                                 "::1:9464",
                                 "[::1]",
                                 "[]:9464",
                                 "[127.0.0.1]:9464",
                                 "127.1:9464",
                                 "0x7f000001:9464",
                                 "0.0.0.0:9464",
                                 "[::]:9464",
                                 ""};
  for (const char* no : refused) EXPECT_FALSE(parse_listen_address(no)) << no;
}

}  // namespace
}  // namespace parapick::common
