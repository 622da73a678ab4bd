#pragma once
// Content hashes name bytes: "xxh3-128:" followed by 32 lowercase hex digits.

#include <string>
#include <string_view>

namespace motionkb {

std::string ContentHash(std::string_view bytes);

}  // namespace motionkb
