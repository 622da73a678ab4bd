// Request framing (api/service/http_framing.h): where a request ends, and every way its head or
// body framing can be wrong or too large, with the status each gets.

#include "api/service/http_framing.h"

#include <gtest/gtest.h>

#include <string>

namespace motionkb {
namespace {

using State = FramingResult::State;

FramingLimits Small() {
  FramingLimits limits;
  limits.max_request_line = 64;
  limits.max_header_bytes = 128;
  limits.max_body_bytes = 100;
  return limits;
}

void ExpectError(const std::string& bytes, int status, const std::string& part = "") {
  SCOPED_TRACE(bytes.substr(0, 80));
  const FramingResult r = Frame(bytes, Small());
  EXPECT_EQ(r.state, State::kError);
  EXPECT_EQ(r.status, status) << r.error;
  if (!part.empty()) {
    EXPECT_NE(r.error.find(part), std::string::npos) << r.error;
  }
}

TEST(HttpFramingTest, AGetEndsAtItsBlankLineAndLeavesThePipelinedNextAlone) {
  const std::string first = "GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n";
  const FramingResult r = Frame(first + "GET /v1/stats HTTP/1.1\r\n", Small());
  ASSERT_EQ(r.state, State::kComplete) << r.error;
  EXPECT_EQ(r.request_bytes, first.size());
  EXPECT_EQ(r.head_bytes, first.size());
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.target, "/v1/health");
  EXPECT_EQ(r.version, "HTTP/1.1");
  EXPECT_FALSE(r.chunked);
}

TEST(HttpFramingTest, EveryPrefixOfARequestIsIncompleteFedByteByByte) {
  const std::string request =
      "POST /v1/search HTTP/1.1\r\nContent-Length: 5\r\nExpect: 100-continue\r\n\r\nhello";
  RequestFramer framer(Small());
  for (size_t n = 0; n < request.size(); ++n) {
    ASSERT_EQ(framer.Advance(std::string_view(request).substr(0, n)).state, State::kIncomplete)
        << n << ": " << framer.result().error;
  }
  const FramingResult& r = framer.Advance(request);
  ASSERT_EQ(r.state, State::kComplete) << r.error;
  EXPECT_EQ(r.request_bytes, request.size());
  EXPECT_EQ(r.content_length, 5u);
  EXPECT_TRUE(r.expect_continue);
  EXPECT_EQ(request.substr(r.expect_begin, r.expect_end - r.expect_begin),
            "Expect: 100-continue\r\n");
}

TEST(HttpFramingTest, ChunkedBodiesAreFramedIncrementallyAndCountDecodedBytes) {
  const std::string head = "POST /v1/clips HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n";
  const std::string body = "5\r\nhello\r\n1a;name=value\r\nabcdefghijklmnopqrstuvwxyz\r\n0\r\n\r\n";
  RequestFramer framer(Small());
  const std::string all = head + body + "GET / HTTP/1.1\r\n\r\n";
  for (size_t n = 0; n < head.size() + body.size(); ++n) {
    ASSERT_EQ(framer.Advance(std::string_view(all).substr(0, n)).state, State::kIncomplete)
        << n << ": " << framer.result().error;
  }
  const FramingResult& r = framer.Advance(all);
  ASSERT_EQ(r.state, State::kComplete) << r.error;
  EXPECT_TRUE(r.chunked);
  EXPECT_EQ(r.body_bytes, 31u);
  EXPECT_EQ(r.request_bytes, head.size() + body.size());
}

TEST(HttpFramingTest, ContentLengthMustBeOneNonNegativeInteger) {
  const std::string head = "POST /v1/search HTTP/1.1\r\n";
  for (const char* bad : {"-1", "+5", "5 5", "0x10", "", "1e3", "99999999999999999999"}) {
    ExpectError(head + "Content-Length: " + bad + "\r\n\r\n", 400, "Content-Length");
  }
  ExpectError(head + "Content-Length: 5\r\nContent-Length: 6\r\n\r\n", 400, "two different");
  const FramingResult same =
      Frame(head + "Content-Length: 2\r\ncontent-length: 2\r\n\r\nab", Small());
  EXPECT_EQ(same.state, State::kComplete) << same.error;
  // An error message quotes a value only when it is printable ASCII.
  const FramingResult binary = Frame(head + "Content-Length: \xff\r\n\r\n", Small());
  EXPECT_EQ(binary.error.find('\xff'), std::string::npos);
}

TEST(HttpFramingTest, TransferCodingsOtherThanOneChunkedAreRefused) {
  const std::string head = "POST /v1/clips HTTP/1.1\r\n";
  ExpectError(head + "Transfer-Encoding: gzip\r\n\r\n", 400, "chunked");
  ExpectError(head + "Transfer-Encoding: gzip, chunked\r\n\r\n", 400);
  ExpectError(head + "Transfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n\r\n", 400);
  ExpectError(head + "Transfer-Encoding: chunked\r\nContent-Length: 3\r\n\r\n", 400,
              "both Content-Length and Transfer-Encoding");
  EXPECT_EQ(Frame(head + "transfer-encoding: Chunked\r\n\r\n0\r\n\r\n", Small()).state,
            State::kComplete);
}

TEST(HttpFramingTest, MalformedHeadsAre400s) {
  ExpectError("GET /\r\n\r\n", 400, "request line");
  ExpectError("GET  / HTTP/1.1\r\n\r\n", 400);
  ExpectError("GET / HTTP/1.1 x\r\n\r\n", 400);
  ExpectError("G(T / HTTP/1.1\r\n\r\n", 400, "method");
  ExpectError("GET / HTTX/1.1\r\n\r\n", 400);
  ExpectError("GET / HTTP/2.0\r\n\r\n", 505);
  ExpectError("GET / HTTP/1.1\r\nHost x\r\n\r\n", 400, "Name: value");
  ExpectError("GET / HTTP/1.1\r\nHo st: x\r\n\r\n", 400);
  ExpectError("GET / HTTP/1.1\r\nA: b\r\n folded\r\n\r\n", 400, "folding");
  ExpectError("GET / HTTP/1.1\nHost: x\r\n\r\n", 400, "LF without CR");
  const char kNul[] = "GET / HTTP/1.1\r\nA: \0\r\n\r\n";
  ExpectError(std::string(kNul, sizeof kNul - 1), 400, "control");
  ExpectError("GET / HTTP/1.1\r\nExpect: 200-ok\r\n\r\n", 417);
  ExpectError("\r\n\r\n", 400);
}

TEST(HttpFramingTest, OversizedHeadsAre414And431EvenBeforeTheyEnd) {
  const std::string long_target = "GET /" + std::string(100, 'a');
  ExpectError(long_target, 414);  // no line end yet
  ExpectError(long_target + " HTTP/1.1\r\n\r\n", 414);
  const std::string big_header = "GET / HTTP/1.1\r\nX-Big: " + std::string(200, 'b');
  ExpectError(big_header, 431);  // no blank line yet
  ExpectError(big_header + "\r\n\r\n", 431);
  // Exactly at the limit is fine: 128 bytes of fields, CRLFs included.
  const std::string fields = "X: " + std::string(123, 'c') + "\r\n";
  ASSERT_EQ(fields.size(), 128u);
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\n" + fields + "\r\n", Small()).state, State::kComplete);
  EXPECT_EQ(Frame("GET / HTTP/1.1\r\nY" + fields + "\r\n", Small()).status, 431);
}

TEST(HttpFramingTest, BodiesOverTheLimitAre413AsSoonAsTheyPassIt) {
  ExpectError("POST / HTTP/1.1\r\nContent-Length: 101\r\n\r\n", 413, "101");
  EXPECT_EQ(Frame("POST / HTTP/1.1\r\nContent-Length: 100\r\n\r\n", Small()).state,
            State::kIncomplete);
  // A chunk whose size alone passes the limit: at its size line, before its data.
  ExpectError("POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n65\r\n", 413);
  ExpectError("POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nffffffffffffffffff\r\n", 413);
  // Many small chunks: at the one that passes it.
  std::string body = "POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n";
  for (int i = 0; i < 10; ++i) body += "a\r\n0123456789\r\n";
  EXPECT_EQ(Frame(body, Small()).state, State::kIncomplete);
  ExpectError(body + "1\r\n", 413);
  // The limit can be lowered once the route is known.
  RequestFramer framer(Small());
  framer.set_max_body_bytes(4);
  EXPECT_EQ(framer.Advance("POST / HTTP/1.1\r\nContent-Length: 5\r\n\r\n").status, 413);
}

TEST(HttpFramingTest, BadChunkFramingIs400) {
  const std::string head = "POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n";
  ExpectError(head + "x\r\n", 400, "hexadecimal");
  ExpectError(head + "0x5\r\n", 400);
  ExpectError(head + "5\r\nhelloX", 400, "CRLF");
  ExpectError(head + "0\r\nTrailer: x\r\n\r\n", 400, "trailers");
  ExpectError(head + std::string(2000, '1'), 400, "chunk-size line");
  ExpectError(head + "5;ext\x01\r\n", 400, "control");
}

TEST(HttpFramingTest, AnErrorOrCompletionIsFinal) {
  RequestFramer framer(Small());
  EXPECT_EQ(framer.Advance("GET / HTTP/1.1\r\n\r\n").state, State::kComplete);
  EXPECT_EQ(framer.Advance("GET / HTTP/1.1\r\n\r\nmore").request_bytes, 18u);
  RequestFramer failed(Small());
  EXPECT_EQ(failed.Advance("GET / HTTP/1.1\r\nContent-Length: -1\r\n\r\n").status, 400);
  EXPECT_EQ(failed.Advance("anything").state, State::kError);
}

}  // namespace
}  // namespace motionkb
