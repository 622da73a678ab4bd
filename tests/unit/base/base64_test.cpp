// base/base64.h: base64url as tokens and paging cursors spell bytes.
#include "base/base64.h"

#include <gtest/gtest.h>

#include <string>

namespace motionkb {
namespace {

TEST(Base64Test, EncodesRfc4648VectorsWithoutPadding) {
  // RFC 4648 section 10, padding dropped.
  EXPECT_EQ(Base64UrlEncode(""), "");
  EXPECT_EQ(Base64UrlEncode("f"), "Zg");
  EXPECT_EQ(Base64UrlEncode("fo"), "Zm8");
  EXPECT_EQ(Base64UrlEncode("foo"), "Zm9v");
  EXPECT_EQ(Base64UrlEncode("foob"), "Zm9vYg");
  EXPECT_EQ(Base64UrlEncode("fooba"), "Zm9vYmE");
  EXPECT_EQ(Base64UrlEncode("foobar"), "Zm9vYmFy");
}

TEST(Base64Test, UsesTheUrlAlphabet) {
  // 0xfb 0xff: "+/8" in the standard alphabet.
  EXPECT_EQ(Base64UrlEncode(std::string("\xfb\xff", 2)), "-_8");
  EXPECT_EQ(Base64UrlDecode("-_8"), std::string("\xfb\xff", 2));
}

TEST(Base64Test, RoundTripsEveryByteValueAndLength) {
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes += static_cast<char>(i);
  for (size_t n = 0; n <= bytes.size(); n += 37) {
    const std::string part = bytes.substr(0, n);
    EXPECT_EQ(Base64UrlDecode(Base64UrlEncode(part)), part) << n << " bytes";
  }
  EXPECT_EQ(Base64UrlDecode(Base64UrlEncode(bytes)), bytes);
}

TEST(Base64Test, DecodesWithAndWithoutPadding) {
  EXPECT_EQ(Base64UrlDecode("Zg"), "f");
  EXPECT_EQ(Base64UrlDecode("Zg=="), "f");
  EXPECT_EQ(Base64UrlDecode("Zm8"), "fo");
  EXPECT_EQ(Base64UrlDecode("Zm8="), "fo");
  EXPECT_EQ(Base64UrlDecode("Zm9v"), "foo");
  EXPECT_EQ(Base64UrlDecode(""), "");
}

TEST(Base64Test, RefusesCharactersOutsideTheAlphabet) {
  EXPECT_EQ(Base64UrlDecode("Zm9v!"), std::nullopt);
  EXPECT_EQ(Base64UrlDecode("Zm+v"), std::nullopt);  // standard alphabet, not url
  EXPECT_EQ(Base64UrlDecode("Zm/v"), std::nullopt);
  EXPECT_EQ(Base64UrlDecode("Zm 9v"), std::nullopt);
  EXPECT_EQ(Base64UrlDecode(std::string("Zm\0v", 4)), std::nullopt);
  EXPECT_EQ(Base64UrlDecode("garbage!"), std::nullopt);
}

TEST(Base64Test, RefusesBadPadding) {
  EXPECT_EQ(Base64UrlDecode("Zg="), std::nullopt);    // padded, but not to a multiple of 4
  EXPECT_EQ(Base64UrlDecode("Zm8=="), std::nullopt);  // more padding than the length needs
  EXPECT_EQ(Base64UrlDecode("Zm9v===="), std::nullopt);
  EXPECT_EQ(Base64UrlDecode("Zm9v=="), std::nullopt);  // a whole group needs none
  EXPECT_EQ(Base64UrlDecode("Z==="), std::nullopt);
  EXPECT_EQ(Base64UrlDecode("Zg==Zm8="), std::nullopt);  // '=' inside the text
  EXPECT_EQ(Base64UrlDecode("="), std::nullopt);
  EXPECT_EQ(Base64UrlDecode("===="), std::nullopt);
}

TEST(Base64Test, RefusesALengthNoEncodingHas) {
  EXPECT_EQ(Base64UrlDecode("Z"), std::nullopt);  // 6 bits are no byte
  EXPECT_EQ(Base64UrlDecode("Zm9vY"), std::nullopt);
}

}  // namespace
}  // namespace motionkb
