#include "api/service/auth.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <sys/random.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <sstream>

#include "base/base64.h"
#include "base/file_bytes.h"

namespace motionkb {
namespace {

constexpr auto kCacheTime = std::chrono::seconds(5);

}  // namespace

std::string_view RoleName(Role role) {
  switch (role) {
    case Role::kReader:
      return "reader";
    case Role::kAuthor:
      return "author";
    case Role::kAdmin:
      return "admin";
    case Role::kNone:
      break;
  }
  return "none";
}

std::optional<Role> ParseRole(std::string_view name) {
  if (name == "reader") return Role::kReader;
  if (name == "author") return Role::kAuthor;
  if (name == "admin") return Role::kAdmin;
  return std::nullopt;
}

Result<std::string> NewToken() {
  std::array<uint8_t, 32> bytes{};
  size_t filled = 0;
  while (filled < bytes.size()) {
    const ssize_t n = getrandom(bytes.data() + filled, bytes.size() - filled, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::IoError(std::string("getrandom: ") + std::strerror(errno));
    }
    filled += static_cast<size_t>(n);
  }
  return "mkb_" + Base64UrlEncode(
                      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

std::string HashToken(std::string_view token) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_Digest(token.data(), token.size(), digest.data(), &length, EVP_sha256(), nullptr);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "sha256:";
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 0xf];
  }
  return out;
}

Result<std::vector<TokenEntry>> ParseTokensFile(std::string_view text, std::string_view label) {
  std::vector<TokenEntry> out;
  int line_number = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t end = std::min(text.find('\n', pos), text.size());
    std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') {
      if (end == text.size()) break;
      continue;
    }
    std::istringstream in(line);
    std::string hash, role_name, name;
    in >> hash >> role_name;
    std::getline(in >> std::ws, name);
    const std::string where = std::string(label) + ":" + std::to_string(line_number) + ": ";
    if (hash.rfind("sha256:", 0) != 0 || hash.size() != 7 + 64 ||
        hash.find_first_not_of("0123456789abcdef", 7) != std::string::npos) {
      return Status::InvalidArgument(where + "expected 'sha256:' and 64 hex digits, found '" +
                                     hash.substr(0, 16) + "'");
    }
    auto role = ParseRole(role_name);
    if (!role) {
      return Status::InvalidArgument(where + "expected a role (reader, author, admin), found '" +
                                     role_name + "'");
    }
    out.push_back({hash, *role, name});
    if (end == text.size()) break;
  }
  return out;
}

Status AppendTokenToFile(const std::string& path, const TokenEntry& entry) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (fd < 0) return Status::IoError(path + ": " + std::strerror(errno));
  std::string line = entry.token_hash + " " + std::string(RoleName(entry.role));
  if (!entry.name.empty()) line += " " + entry.name;
  line += "\n";
  const ssize_t written = ::write(fd, line.data(), line.size());
  const int saved = errno;
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (written != static_cast<ssize_t>(line.size()) || !synced) {
    return Status::IoError(path + ": " + std::strerror(saved));
  }
  return Status::Ok();
}

Result<std::unique_ptr<TokenVerifier>> TokenVerifier::FromFile(const std::string& path) {
  std::unique_ptr<TokenVerifier> verifier(new TokenVerifier());
  verifier->file_ = path;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Status::NotFound(path + ": no such tokens file");
  MOTIONKB_RETURN_IF_ERROR(verifier->ReloadFileIfChanged());
  return verifier;
}

std::unique_ptr<TokenVerifier> TokenVerifier::FromLibrary(LibraryLookup lookup) {
  std::unique_ptr<TokenVerifier> verifier(new TokenVerifier());
  verifier->lookup_ = std::move(lookup);
  return verifier;
}

// Called with mutex_ held.
Status TokenVerifier::ReloadFileIfChanged() {
  std::error_code ec;
  const auto mtime = std::filesystem::last_write_time(file_, ec);
  if (ec) return Status::IoError(file_ + ": " + ec.message());
  if (mtime == file_mtime_ && !cache_.empty()) return Status::Ok();
  auto text = ReadFileBytes(file_);
  if (!text.ok()) return text.status();
  auto entries = ParseTokensFile(*text, file_);
  if (!entries.ok()) return entries.status();
  cache_.clear();
  const auto never = std::chrono::steady_clock::time_point::max();
  for (TokenEntry& entry : *entries) {
    std::string hash = entry.token_hash;
    cache_[hash] = {std::move(entry), never};
  }
  file_mtime_ = mtime;
  return Status::Ok();
}

TokenEntry TokenVerifier::Verify(std::string_view token,
                                 std::chrono::steady_clock::time_point now) {
  if (token.empty()) return {};
  const std::string hash = HashToken(token);
  if (!file_.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    // At most once per cache time, a changed file may add tokens or remove cached ones.
    if (now >= file_checked_ + kCacheTime || !cache_.contains(hash)) {
      file_checked_ = now;
      if (!ReloadFileIfChanged().ok()) return {};
    }
    auto it = cache_.find(hash);
    return it != cache_.end() ? it->second.entry : TokenEntry{};
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = cache_.find(hash);
    if (it != cache_.end() && it->second.expires > now) return it->second.entry;
  }
  // The library lookup runs without the lock, so that one slow miss does not hold up every
  // other request's check; two concurrent misses for one token both look it up, harmlessly.
  auto record = lookup_(hash);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!record.ok()) {
    cache_.erase(hash);
    return {};
  }
  auto role = ParseRole(record->role);
  if (!role) return {};
  TokenEntry entry{hash, *role, record->name};
  if (cache_.size() > 10000) cache_.clear();  // bounded: tokens are few, hashes could be many
  cache_[hash] = {entry, now + kCacheTime};
  return entry;
}

int64_t TokenVerifier::known_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return file_.empty() ? -1 : static_cast<int64_t>(cache_.size());
}

}  // namespace motionkb
