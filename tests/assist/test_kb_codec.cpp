// SHA-1, base64 and WebSocket frames against the test vectors of RFC 3174, RFC 4648 and
// RFC 6455, plus OpenSSL's SHA-1 as a second implementation on random inputs.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "mobimo/assist/kb_codec.hpp"
#include "mobimo/assist/kb_websocket.hpp"

#ifdef MOBIMO_TEST_OPENSSL
#include <openssl/sha.h>
#endif

namespace mobimo::assist {
namespace {

std::string hexOf(const std::array<std::uint8_t, 20>& digest) {
  return toHex(std::string_view(reinterpret_cast<const char*>(digest.data()), digest.size()));
}

std::string bytes(std::initializer_list<int> values) {
  std::string s;
  for (const int v : values) s.push_back(static_cast<char>(v));
  return s;
}

TEST(Sha1, Rfc3174TestVectors) {
  // RFC 3174 section 7.3: TEST1..TEST4 (TEST4 repeated 10 times, TEST3 a million times)
  EXPECT_EQ(hexOf(sha1("abc")), "a9993e364706816aba3e25717850c26c9cd0d89d");
  EXPECT_EQ(hexOf(sha1("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "84983e441c3bd26ebaae4aa1f95129e5e54670f1");
  EXPECT_EQ(hexOf(sha1(std::string(1000000, 'a'))), "34aa973cd4c4daa4f61eeb2bdbad27316534016f");
  std::string test4;
  for (int i = 0; i < 10; ++i) {
    test4 += "0123456701234567012345670123456701234567012345670123456701234567";
  }
  EXPECT_EQ(hexOf(sha1(test4)), "dea356a2cddd90c7a7ecedc5ebb563934f460452");
  // FIPS 180 example of the empty message
  EXPECT_EQ(hexOf(sha1("")), "da39a3ee5e6b4b0d3255bfef95601890afd80709");
}

TEST(Sha1, PaddingBoundaries) {
  // lengths around the 55/56/64-byte padding boundaries, where one more block is needed
  // (values from `printf ... | sha1sum`)
  EXPECT_EQ(hexOf(sha1(std::string(55, 'a'))), "c1c8bbdc22796e28c0e15163d20899b65621d65a");
  EXPECT_EQ(hexOf(sha1(std::string(56, 'a'))), "c2db330f6083854c99d4b5bfb6e8f29f201be699");
  EXPECT_EQ(hexOf(sha1(std::string(64, 'a'))), "0098ba824b5c16427bd7a1122a5a442a25ec644d");
}

#ifdef MOBIMO_TEST_OPENSSL
TEST(Sha1, MatchesOpenSslOnRandomInputs) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 500; ++trial) {
    std::string input(std::uniform_int_distribution<int>(0, 300)(rng), '\0');
    for (char& c : input) c = static_cast<char>(rng());
    unsigned char expected[SHA_DIGEST_LENGTH];
    SHA1(reinterpret_cast<const unsigned char*>(input.data()), input.size(), expected);
    const auto digest = sha1(input);
    ASSERT_TRUE(std::equal(digest.begin(), digest.end(), expected)) << "length " << input.size();
  }
}
#endif

TEST(Base64, Rfc4648TestVectors) {
  // RFC 4648 section 10
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    EXPECT_EQ(base64Encode(plain), encoded);
    const auto decoded = base64Decode(encoded);
    ASSERT_TRUE(decoded.has_value()) << encoded;
    EXPECT_EQ(*decoded, plain);
  }
}

TEST(Base64, RejectsMalformedInput) {
  EXPECT_FALSE(base64Decode("Zg=").has_value());       // length not a multiple of 4
  EXPECT_FALSE(base64Decode("Z===").has_value());      // three padding characters
  EXPECT_FALSE(base64Decode("Zg==Zg==").has_value());  // padding in the middle
  EXPECT_FALSE(base64Decode("Zm9*").has_value());      // outside the alphabet
  EXPECT_FALSE(base64Decode("Zm=v").has_value());      // data after padding
}

TEST(Base64, RoundTripsRandomBytes) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    std::string input(std::uniform_int_distribution<int>(0, 100)(rng), '\0');
    for (char& c : input) c = static_cast<char>(rng());
    const std::string encoded = base64Encode(input);
    EXPECT_EQ(encoded.size(), (input.size() + 2) / 3 * 4);
    EXPECT_EQ(base64Decode(encoded).value(), input);
  }
}

TEST(WebSocket, HandshakeAcceptFromRfc6455) {
  // RFC 6455 section 1.3
  EXPECT_EQ(webSocketAccept("dGhlIHNhbXBsZSBub25jZQ=="), "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
}

TEST(WebSocket, FramesFromRfc6455Section57) {
  // a single-frame unmasked text message "Hello"
  EXPECT_EQ(encodeWsFrame(WsOpcode::Text, "Hello"),
            bytes({0x81, 0x05, 0x48, 0x65, 0x6c, 0x6c, 0x6f}));
  // a single-frame masked text message "Hello"
  const std::string masked =
      bytes({0x81, 0x85, 0x37, 0xfa, 0x21, 0x3d, 0x7f, 0x9f, 0x4d, 0x51, 0x58});
  EXPECT_EQ(
      encodeWsFrame(WsOpcode::Text, "Hello", std::array<std::uint8_t, 4>{0x37, 0xfa, 0x21, 0x3d}),
      masked);
  const WsDecodeResult r = decodeWsFrame(masked, 1 << 20);
  ASSERT_EQ(r.status, WsDecodeResult::Status::Frame);
  EXPECT_EQ(r.frame.payload, "Hello");
  EXPECT_TRUE(r.frame.masked);
  EXPECT_EQ(r.consumed, masked.size());
  // a fragmented unmasked text message: "Hel" then "lo"
  const WsDecodeResult first = decodeWsFrame(bytes({0x01, 0x03, 0x48, 0x65, 0x6c}), 100);
  ASSERT_EQ(first.status, WsDecodeResult::Status::Frame);
  EXPECT_FALSE(first.frame.fin);
  EXPECT_EQ(first.frame.opcode, WsOpcode::Text);
  const WsDecodeResult second = decodeWsFrame(bytes({0x80, 0x02, 0x6c, 0x6f}), 100);
  ASSERT_EQ(second.status, WsDecodeResult::Status::Frame);
  EXPECT_TRUE(second.frame.fin);
  EXPECT_EQ(second.frame.opcode, WsOpcode::Continuation);
  EXPECT_EQ(first.frame.payload + second.frame.payload, "Hello");
  // unmasked ping "Hello"
  EXPECT_EQ(encodeWsFrame(WsOpcode::Ping, "Hello"),
            bytes({0x89, 0x05, 0x48, 0x65, 0x6c, 0x6c, 0x6f}));
  // 256 bytes binary: 16-bit length; 64 KiB: 64-bit length
  EXPECT_EQ(encodeWsFrame(WsOpcode::Binary, std::string(256, 'x')).substr(0, 4),
            bytes({0x82, 0x7E, 0x01, 0x00}));
  EXPECT_EQ(encodeWsFrame(WsOpcode::Binary, std::string(65536, 'x')).substr(0, 10),
            bytes({0x82, 0x7F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00}));
}

TEST(WebSocket, DecoderNeedsWholeFrameAndRejectsProtocolErrors) {
  const std::string frame = encodeWsFrame(WsOpcode::Text, std::string(300, 'y'));
  for (std::size_t cut = 0; cut < frame.size(); cut += 37) {
    EXPECT_EQ(decodeWsFrame(std::string_view(frame).substr(0, cut), 1 << 20).status,
              WsDecodeResult::Status::NeedMore);
  }
  EXPECT_EQ(decodeWsFrame(frame, 100).status, WsDecodeResult::Status::TooLarge);
  // reserved bit, unknown opcode, fragmented ping, ping longer than 125, non-minimal length
  EXPECT_EQ(decodeWsFrame(bytes({0xC1, 0x00}), 100).status, WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x83, 0x00}), 100).status, WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x09, 0x00}), 100).status, WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x89, 0x7E, 0x00, 0x7E}), 1000).status,
            WsDecodeResult::Status::ProtocolError);
  EXPECT_EQ(decodeWsFrame(bytes({0x81, 0x7E, 0x00, 0x05}), 1000).status,
            WsDecodeResult::Status::ProtocolError);
}

TEST(WebSocket, EncodeDecodeRoundTripWithRandomMasks) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 70000)(rng) >> (rng() % 9);
    std::string payload(n, '\0');
    for (char& c : payload) c = static_cast<char>(rng());
    const std::array<std::uint8_t, 4> mask{
        static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
        static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng())};
    const std::string frame = encodeWsFrame(WsOpcode::Binary, payload, mask);
    const WsDecodeResult r = decodeWsFrame(frame + "trailing", 1 << 20);
    ASSERT_EQ(r.status, WsDecodeResult::Status::Frame);
    EXPECT_EQ(r.frame.payload, payload);
    EXPECT_EQ(r.consumed, frame.size());
  }
}

}  // namespace
}  // namespace mobimo::assist
