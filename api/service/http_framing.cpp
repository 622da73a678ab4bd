#include "api/service/http_framing.h"

#include <algorithm>

namespace motionkb {
namespace {

bool IsTokenChar(unsigned char c) {
  if (c >= '0' && c <= '9') return true;
  if ((c | 0x20) >= 'a' && (c | 0x20) <= 'z') return true;
  return std::string_view("!#$%&'*+-.^_`|~").find(static_cast<char>(c)) != std::string_view::npos;
}

// A byte that may not appear in a request line or header field (HTAB is allowed in values).
bool IsControl(unsigned char c) { return (c < 0x20 && c != '\t') || c == 0x7f; }

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    auto lower = [](char c) {
      return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

std::string_view TrimOws(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// A header value quoted in an error message only when it is short printable ASCII (problem
// bodies are JSON and must stay valid UTF-8).
std::string Quoted(std::string_view value) {
  if (value.size() > 40) return "";
  for (unsigned char c : value) {
    if (c < 0x20 || c >= 0x7f) return "";
  }
  return " '" + std::string(value) + "'";
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

const FramingResult& RequestFramer::Fail(int status, std::string error) {
  result_.state = FramingResult::State::kError;
  result_.status = status;
  result_.error = std::move(error);
  return result_;
}

const FramingResult& RequestFramer::Advance(std::string_view bytes) {
  if (result_.state != FramingResult::State::kIncomplete) return result_;
  if (!result_.head_complete) {
    // The head ends at the first blank line; every line must end in CRLF (checked below), so
    // that is the first CRLF CRLF.
    const size_t from = scanned_ >= 3 ? scanned_ - 3 : 0;
    const size_t end = bytes.find("\r\n\r\n", from);
    const size_t line_end = bytes.find("\r\n");
    if (end == std::string_view::npos) {
      scanned_ = bytes.size();
      if (line_end == std::string_view::npos) {
        if (bytes.size() > limits_.max_request_line) {
          return Fail(414, "the request line is longer than " +
                               std::to_string(limits_.max_request_line) + " bytes");
        }
      } else if (line_end + 2 > limits_.max_request_line) {
        return Fail(414, "the request line is longer than " +
                             std::to_string(limits_.max_request_line) + " bytes");
      } else if (bytes.size() - (line_end + 2) > limits_.max_header_bytes + 2) {
        return Fail(431, "the request's header fields are larger than " +
                             std::to_string(limits_.max_header_bytes) + " bytes");
      }
      return result_;
    }
    if (line_end + 2 > limits_.max_request_line) {
      return Fail(414, "the request line is longer than " +
                           std::to_string(limits_.max_request_line) + " bytes");
    }
    // Header fields: from after the request line up to the blank line (their last CRLF
    // included; 0 bytes when there are none).
    const size_t fields = end + 2 > line_end + 2 ? end + 2 - (line_end + 2) : 0;
    if (fields > limits_.max_header_bytes) {
      return Fail(431, "the request's header fields are larger than " +
                           std::to_string(limits_.max_header_bytes) + " bytes");
    }
    result_.head_bytes = end + 4;
    ParseHead(bytes.substr(0, result_.head_bytes));
    if (result_.state != FramingResult::State::kIncomplete) return result_;
    result_.head_complete = true;
    pos_ = result_.head_bytes;
  }
  AdvanceBody(bytes);
  return result_;
}

void RequestFramer::ParseHead(std::string_view head) {
  // head ends in CRLF CRLF; split it into CRLF-terminated lines.
  std::string_view rest = head.substr(0, head.size() - 2);
  bool first = true;
  bool has_length = false, has_encoding = false;
  while (!rest.empty()) {
    const size_t crlf = rest.find("\r\n");
    const std::string_view line = rest.substr(0, crlf);
    const size_t line_offset = static_cast<size_t>(line.data() - head.data());
    rest.remove_prefix(crlf + 2);
    for (unsigned char c : line) {
      if (IsControl(c)) {
        Fail(400, c == '\n' ? "a line of the request head ends in LF without CR"
                            : "the request head has a control character");
        return;
      }
    }
    if (first) {
      first = false;
      const size_t sp1 = line.find(' ');
      const size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
      if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos) {
        Fail(400, "the request line is not 'METHOD TARGET HTTP/1.1'");
        return;
      }
      const std::string_view method = line.substr(0, sp1);
      const std::string_view target = line.substr(sp1 + 1, sp2 - sp1 - 1);
      const std::string_view version = line.substr(sp2 + 1);
      if (method.empty() || !std::all_of(method.begin(), method.end(), [](char c) {
            return IsTokenChar(static_cast<unsigned char>(c));
          })) {
        Fail(400, "the request method is not a token");
        return;
      }
      if (target.empty() || target.find('\t') != std::string_view::npos) {
        Fail(400, "the request target is empty or has a tab");
        return;
      }
      if (version != "HTTP/1.1" && version != "HTTP/1.0") {
        const bool http = version.size() == 8 && version.substr(0, 5) == "HTTP/" &&
                          HexDigit(version[5]) >= 0 && HexDigit(version[5]) <= 9 &&
                          version[6] == '.' && HexDigit(version[7]) >= 0 &&
                          HexDigit(version[7]) <= 9;
        if (http) {
          Fail(505, "only HTTP/1.1 and HTTP/1.0 are served");
        } else {
          Fail(400, "the request line does not end in an HTTP version");
        }
        return;
      }
      result_.method = method;
      result_.target = target;
      result_.version = version;
      continue;
    }
    if (line.empty()) continue;  // (cannot happen: the first blank line ends the head)
    if (line.front() == ' ' || line.front() == '\t') {
      Fail(400, "a header line starts with white space (obsolete line folding)");
      return;
    }
    const size_t colon = line.find(':');
    const std::string_view name = line.substr(0, colon);
    if (colon == std::string_view::npos || name.empty() ||
        !std::all_of(name.begin(), name.end(),
                     [](char c) { return IsTokenChar(static_cast<unsigned char>(c)); })) {
      Fail(400, "a header line is not 'Name: value'");
      return;
    }
    const std::string_view value = TrimOws(line.substr(colon + 1));
    if (EqualsIgnoreCase(name, "Content-Length")) {
      uint64_t length = 0;
      bool digits = !value.empty() && value.size() <= 19;
      for (char c : value) digits = digits && c >= '0' && c <= '9';
      if (!digits) {
        Fail(400, "Content-Length" + Quoted(value) + " is not a non-negative integer");
        return;
      }
      for (char c : value) length = length * 10 + static_cast<uint64_t>(c - '0');
      if (has_length && length != result_.content_length) {
        Fail(400, "the request has two different Content-Length headers");
        return;
      }
      has_length = true;
      result_.content_length = length;
    } else if (EqualsIgnoreCase(name, "Transfer-Encoding")) {
      if (has_encoding || !EqualsIgnoreCase(value, "chunked")) {
        Fail(400, "the only transfer coding served is one 'Transfer-Encoding: chunked'");
        return;
      }
      has_encoding = true;
      result_.chunked = true;
    } else if (EqualsIgnoreCase(name, "Expect")) {
      if (!EqualsIgnoreCase(value, "100-continue") || result_.expect_continue) {
        Fail(417, "the only expectation served is one 'Expect: 100-continue'");
        return;
      }
      result_.expect_continue = true;
      result_.expect_begin = line_offset;
      result_.expect_end = line_offset + line.size() + 2;
    }
  }
  if (has_length && has_encoding) {
    Fail(400, "the request has both Content-Length and Transfer-Encoding");
    return;
  }
}

void RequestFramer::AdvanceBody(std::string_view bytes) {
  if (!result_.chunked) {
    if (!body_checked_) {
      body_checked_ = true;
      if (result_.content_length > limits_.max_body_bytes) {
        Fail(413, "the request body has " + std::to_string(result_.content_length) +
                      " bytes; this route takes " + std::to_string(limits_.max_body_bytes) +
                      " at most");
        return;
      }
    }
    const size_t have = bytes.size() - result_.head_bytes;
    result_.body_bytes = std::min<uint64_t>(have, result_.content_length);
    if (have >= result_.content_length) {
      result_.state = FramingResult::State::kComplete;
      result_.request_bytes = result_.head_bytes + static_cast<size_t>(result_.content_length);
    }
    return;
  }
  AdvanceChunks(bytes);
}

void RequestFramer::AdvanceChunks(std::string_view bytes) {
  while (pos_ < bytes.size() && result_.state == FramingResult::State::kIncomplete) {
    switch (chunk_) {
      case Chunk::kSizeLine: {
        const std::string_view rest = bytes.substr(pos_);
        const size_t crlf = rest.find("\r\n");
        if (crlf == std::string_view::npos) {
          if (rest.size() > limits_.max_chunk_line) {
            Fail(400, "a chunk-size line is longer than " + std::to_string(limits_.max_chunk_line) +
                          " bytes");
          }
          return;  // (searched again from the line's start: it is short)
        }
        if (crlf + 2 > limits_.max_chunk_line) {
          Fail(400, "a chunk-size line is longer than " + std::to_string(limits_.max_chunk_line) +
                        " bytes");
          return;
        }
        const std::string_view line = rest.substr(0, crlf);
        size_t i = 0;
        uint64_t size = 0;
        bool over = false;
        while (i < line.size() && HexDigit(line[i]) >= 0) {
          if (size > (UINT64_MAX >> 4)) over = true;
          size = (size << 4) | static_cast<uint64_t>(HexDigit(line[i]));
          ++i;
        }
        if (i == 0) {
          Fail(400, "a chunk does not start with its size in hexadecimal");
          return;
        }
        size_t j = i;
        while (j < line.size() && (line[j] == ' ' || line[j] == '\t')) ++j;
        if (j < line.size() && line[j] != ';') {
          Fail(400, "a chunk-size line has bytes after the size that are not an extension");
          return;
        }
        for (unsigned char c : line.substr(j)) {
          if (IsControl(c)) {
            Fail(400, "a chunk extension has a control character");
            return;
          }
        }
        if (over || size > limits_.max_body_bytes - result_.body_bytes) {
          Fail(413, "the request body is larger than " + std::to_string(limits_.max_body_bytes) +
                        " bytes, the most this route takes");
          return;
        }
        pos_ += crlf + 2;
        if (size == 0) {
          chunk_ = Chunk::kLastEnd;
        } else {
          chunk_left_ = size;
          chunk_ = Chunk::kData;
        }
        break;
      }
      case Chunk::kData: {
        const uint64_t take = std::min<uint64_t>(chunk_left_, bytes.size() - pos_);
        pos_ += static_cast<size_t>(take);
        chunk_left_ -= take;
        result_.body_bytes += take;
        if (chunk_left_ == 0) chunk_ = Chunk::kDataEnd;
        break;
      }
      case Chunk::kDataEnd:
      case Chunk::kLastEnd: {
        if (bytes.size() - pos_ < 2) {
          if (bytes[pos_] != '\r') Fail(400, "a chunk's data is not followed by CRLF");
          return;
        }
        if (bytes.substr(pos_, 2) != "\r\n") {
          Fail(400, chunk_ == Chunk::kLastEnd ? "chunked trailers are not accepted"
                                              : "a chunk's data is not followed by CRLF");
          return;
        }
        pos_ += 2;
        if (chunk_ == Chunk::kLastEnd) {
          result_.state = FramingResult::State::kComplete;
          result_.request_bytes = pos_;
        } else {
          chunk_ = Chunk::kSizeLine;
        }
        break;
      }
    }
  }
}

FramingResult Frame(std::string_view bytes, const FramingLimits& limits) {
  RequestFramer framer(limits);
  return framer.Advance(bytes);
}

}  // namespace motionkb
