#pragma once
// The one way the readers take a file's bytes.

#include <cstddef>
#include <string>

#include "base/status.h"

namespace motionkb {

// A regular file's bytes. Anything else (a device, a FIFO, a directory) is an IoError and a
// file over `max_bytes` an InvalidArgument, both naming the path; never throws.
Result<std::string> ReadFileBytes(const std::string& path, size_t max_bytes = size_t{1} << 30);

}  // namespace motionkb
