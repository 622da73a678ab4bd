#pragma once
// Where one HTTP/1.1 request ends in a stream of bytes: the request line and header block, then
// a body framed by Content-Length or by chunked transfer coding, under size limits. No sockets
// and no clocks: the service's front (api/service/http_front.h) feeds it the bytes a connection has
// sent so far and hands a request to a worker only once this says it is complete; a fuzz
// target can feed it anything.
//
// It is stricter than cpp-httplib's own parser on purpose, so that the bytes it calls one
// request are read by httplib as exactly that request: every line ends in CRLF, no obsolete
// line folding, no control bytes in the head, one Content-Length of digits only, the only
// transfer coding is "chunked" (and not beside a Content-Length), no chunked trailers.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace motionkb {

struct FramingLimits {
  size_t max_request_line = 8192;       // the request line with its CRLF; longer: 414
  size_t max_header_bytes = 8192;       // the header fields after the request line; more: 431
  uint64_t max_body_bytes = 64u << 20;  // the body (decoded from chunks); more: 413
  size_t max_chunk_line = 1024;         // a chunk-size line with its extensions; longer: 400
};

struct FramingResult {
  enum class State {
    kIncomplete,  // more bytes are needed
    kComplete,    // the request is request_bytes long
    kError,       // answer `status` with `error` and close the connection
  };
  State state = State::kIncomplete;
  int status = 0;     // kError: 400, 413, 414, 417, 431 or 505
  std::string error;  // kError: what is wrong, for the client (no raw request bytes in it)

  // Set once the head (request line, header fields, blank line) is complete and valid.
  bool head_complete = false;
  size_t head_bytes = 0;  // the head's bytes, its blank line included
  std::string method, target, version;
  bool chunked = false;
  uint64_t content_length = 0;  // when not chunked (0 when there is no Content-Length)
  bool expect_continue = false;
  // The "Expect: 100-continue" header line, CRLF included, as [begin, end) offsets into the
  // head (both 0 when there is none): the front answers it and leaves it out of the request.
  size_t expect_begin = 0, expect_end = 0;

  uint64_t body_bytes = 0;   // body bytes seen so far (decoded: chunk framing not counted)
  size_t request_bytes = 0;  // kComplete: the whole request, head and framed body
};

// Frames one request, resuming where the last call stopped: Advance is given everything the
// request has sent so far (a longer prefix each time; bytes past the request's end, such as a
// pipelined next request, are not looked at), and each byte is examined about once over all
// calls, so a body trickling in small reads costs linear time. Never throws.
class RequestFramer {
 public:
  explicit RequestFramer(const FramingLimits& limits = {}) : limits_(limits) {}

  const FramingResult& Advance(std::string_view bytes);
  const FramingResult& result() const { return result_; }
  // The body limit, once the head says which route the request is for; takes effect from
  // the next Advance (a Content-Length over it is then a 413 at once).
  void set_max_body_bytes(uint64_t max) { limits_.max_body_bytes = max; }

 private:
  const FramingResult& Fail(int status, std::string error);
  void ParseHead(std::string_view head);
  void AdvanceBody(std::string_view bytes);
  void AdvanceChunks(std::string_view bytes);

  enum class Chunk { kSizeLine, kData, kDataEnd, kLastEnd };
  FramingLimits limits_;
  FramingResult result_;
  size_t scanned_ = 0;  // head: bytes already searched for the blank line
  bool body_checked_ = false;
  Chunk chunk_ = Chunk::kSizeLine;
  size_t pos_ = 0;           // chunked: the next byte to parse
  uint64_t chunk_left_ = 0;  // chunked: data bytes of the current chunk still to come
};

// One-shot framing of `bytes` (what a fuzz target calls). Never throws.
FramingResult Frame(std::string_view bytes, const FramingLimits& limits);

}  // namespace motionkb
