// Base64 of live mode's updates: RFC 4648's test vectors.
#include <gtest/gtest.h>

#include <string>

#include "live/base64.h"

namespace radiosity {
namespace {

std::string encoded(const std::string& text) { return base64(text.data(), text.size()); }

TEST(Base64, Rfc4648TestVectors) {
  EXPECT_EQ(encoded(""), "");
  EXPECT_EQ(encoded("f"), "Zg==");
  EXPECT_EQ(encoded("fo"), "Zm8=");
  EXPECT_EQ(encoded("foo"), "Zm9v");
  EXPECT_EQ(encoded("foob"), "Zm9vYg==");
  EXPECT_EQ(encoded("fooba"), "Zm9vYmE=");
  EXPECT_EQ(encoded("foobar"), "Zm9vYmFy");
  EXPECT_EQ(encoded(std::string("\xff\xfe\x00", 3)), "//4A");
}

}  // namespace
}  // namespace radiosity
