// Request framing (api/service/http_framing.h), what the service's front runs on every byte a
// client sends before httplib sees the request: one-shot, and the same bytes fed in growing
// prefixes as a slow client sends them, which must frame the same way.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "api/service/http_framing.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes = motionkb::fuzz::AsText(data, size);
  motionkb::FramingLimits limits;
  limits.max_body_bytes = 4096;  // small, so that the 413 paths are reached too
  const motionkb::FramingResult whole = motionkb::Frame(bytes, limits);
  // Growing prefixes, cut where the input's own bytes say (deterministic per input).
  motionkb::RequestFramer framer(limits);
  size_t end = 0;
  const motionkb::FramingResult* step = &framer.result();
  while (end < bytes.size() && step->state == motionkb::FramingResult::State::kIncomplete) {
    end = std::min(bytes.size(), end + 1 + static_cast<uint8_t>(bytes[end]) % 7);
    step = &framer.Advance(bytes.substr(0, end));
  }
  if (step->state != whole.state || step->status != whole.status ||
      (whole.state == motionkb::FramingResult::State::kComplete &&
       step->request_bytes != whole.request_bytes)) {
    std::fprintf(stderr, "framing in pieces disagrees with framing at once: %d/%d vs %d/%d\n",
                 static_cast<int>(step->state), step->status, static_cast<int>(whole.state),
                 whole.status);
    std::abort();
  }
  return 0;
}
