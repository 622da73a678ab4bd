#pragma once
// Who may use the service: bearer tokens with a role (reader < author < admin), stored only as
// SHA-256 hashes, either in the library (table api_tokens) or in a tokens file.
//
// A tokens file has one token a line, `sha256:HEX ROLE [NAME]`; blank lines and lines starting
// with '#' are ignored. `motionkb token add --tokens FILE` appends to it (mode 0600).

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "base/status.h"
#include "db/library.h"

namespace motionkb {

enum class Role { kNone = 0, kReader = 1, kAuthor = 2, kAdmin = 3 };

// "reader", "author", "admin"; "none" for kNone.
std::string_view RoleName(Role role);
// The inverse of RoleName for the three real roles; nullopt otherwise.
std::optional<Role> ParseRole(std::string_view name);

// A new random token: "mkb_" followed by 43 base64url characters (256 random bits).
Result<std::string> NewToken();
// "sha256:" + the lowercase hex SHA-256 of the token's bytes.
std::string HashToken(std::string_view token);

struct TokenEntry {
  std::string token_hash;
  Role role = Role::kNone;
  std::string name;
};

// Parses a tokens file's text; errors name the line.
Result<std::vector<TokenEntry>> ParseTokensFile(std::string_view text, std::string_view label);
// Appends a token line to `path`, creating it with mode 0600.
Status AppendTokenToFile(const std::string& path, const TokenEntry& entry);

// Answers "which role does this bearer token have". Thread-safe. Known hashes are cached for 5
// seconds, so a token removed from the library or the file stops working within that time;
// unknown hashes are looked up on each miss (a tokens file is re-read when it changed on disk).
class TokenVerifier {
 public:
  // Looks a token hash up in the library; used on cache misses. Must be thread-safe.
  using LibraryLookup = std::function<Result<TokenRecord>(const std::string& token_hash)>;

  // Tokens from a file.
  static Result<std::unique_ptr<TokenVerifier>> FromFile(const std::string& path);
  // Tokens from the library.
  static std::unique_ptr<TokenVerifier> FromLibrary(LibraryLookup lookup);

  // The role and name of `token`; kNone when it is unknown.
  TokenEntry Verify(std::string_view token) {
    return Verify(token, std::chrono::steady_clock::now());
  }
  // The same at a given time (tests drive the cache's clock with it).
  TokenEntry Verify(std::string_view token, std::chrono::steady_clock::time_point now);
  // How many tokens are known (for the startup log); -1 when they live in the library.
  int64_t known_count() const;

 private:
  TokenVerifier() = default;
  Status ReloadFileIfChanged();

  std::string file_;  // "" when tokens live in the library
  std::filesystem::file_time_type file_mtime_{};
  std::chrono::steady_clock::time_point file_checked_{};  // when the file's mtime was last read
  LibraryLookup lookup_;
  mutable std::mutex mutex_;
  struct Cached {
    TokenEntry entry;
    std::chrono::steady_clock::time_point expires;
  };
  std::unordered_map<std::string, Cached> cache_;  // by hash
};

}  // namespace motionkb
