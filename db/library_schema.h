#pragma once
// The library's SQL schema as an ordered list of migrations: migration i (0-based) takes a
// library from schema version i to i + 1. Never edit a released migration; append one.

#include <span>
#include <string_view>

namespace motionkb {

std::span<const std::string_view> LibraryMigrations();

}  // namespace motionkb
