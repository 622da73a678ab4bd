// TokenVerifier: tokens from a file or the library, the cache's lifetime, and that a library
// lookup does not hold up other requests' checks.

#include "api/service/auth.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

#include "tests/support/test_support.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using std::chrono::seconds;
using Clock = std::chrono::steady_clock;

// Writes the tokens file and moves its mtime forward, so a rewrite within one clock tick of
// the file system still counts as a change.
void WriteTokens(const std::string& path, const std::string& text) {
  const bool existed = fs::exists(path);
  const auto before = existed ? fs::last_write_time(path) : fs::file_time_type{};
  std::ofstream(path, std::ios::trunc) << text;
  if (existed) fs::last_write_time(path, before + seconds(1));
}

std::string Line(const std::string& token, const char* role) {
  return HashToken(token) + " " + role + "\n";
}

TEST(TokenVerifierTest, AFileTokenWorksAtOnceAndStopsWithinTheCacheTimeOnceRemoved) {
  testing::TempDir temp;
  const std::string path = temp.File("tokens.txt");
  WriteTokens(path, Line("mkb_reader", "reader"));
  auto verifier = TokenVerifier::FromFile(path);
  ASSERT_TRUE(verifier.ok()) << verifier.status().message();
  const Clock::time_point t0 = Clock::now();
  EXPECT_EQ((*verifier)->Verify("mkb_reader", t0).role, Role::kReader);
  EXPECT_EQ((*verifier)->Verify("mkb_admin", t0).role, Role::kNone);

  // Added: the next check of that token re-reads the changed file.
  WriteTokens(path, Line("mkb_reader", "reader") + Line("mkb_admin", "admin"));
  EXPECT_EQ((*verifier)->Verify("mkb_admin", t0 + seconds(1)).role, Role::kAdmin);

  // Removed: still known from the cache for a moment, gone once the cache time has passed.
  WriteTokens(path, Line("mkb_admin", "admin"));
  EXPECT_EQ((*verifier)->Verify("mkb_reader", t0 + seconds(2)).role, Role::kReader);
  EXPECT_EQ((*verifier)->Verify("mkb_reader", t0 + seconds(7)).role, Role::kNone);
  EXPECT_EQ((*verifier)->Verify("mkb_admin", t0 + seconds(7)).role, Role::kAdmin);
  EXPECT_EQ((*verifier)->Verify("", t0 + seconds(7)).role, Role::kNone);
}

TEST(TokenVerifierTest, ABrokenTokensFileNamesItsLine) {
  testing::TempDir temp;
  const std::string path = temp.File("tokens.txt");
  WriteTokens(path, Line("mkb_a", "reader") + "sha256:abc reader\n");
  auto verifier = TokenVerifier::FromFile(path);
  ASSERT_FALSE(verifier.ok());
  EXPECT_NE(verifier.status().message().find(path + ":2:"), std::string::npos)
      << verifier.status().message();
}

TEST(TokenVerifierTest, LibraryTokensAreCachedForTheCacheTime) {
  std::atomic<int> lookups{0};
  std::atomic<bool> present{true};
  auto verifier = TokenVerifier::FromLibrary([&](const std::string& hash) -> Result<TokenRecord> {
    ++lookups;
    if (!present || hash != HashToken("mkb_author")) return Status::NotFound("no such token");
    return TokenRecord{
        .id = 1, .name = "ci", .role = "author", .token_hash = hash, .created_at = ""};
  });
  const Clock::time_point t0 = Clock::now();
  EXPECT_EQ(verifier->Verify("mkb_author", t0).role, Role::kAuthor);
  EXPECT_EQ(verifier->Verify("mkb_author", t0 + seconds(1)).name, "ci");
  EXPECT_EQ(lookups, 1) << "a cached token is not looked up again";
  present = false;
  EXPECT_EQ(verifier->Verify("mkb_author", t0 + seconds(4)).role, Role::kAuthor);
  EXPECT_EQ(verifier->Verify("mkb_author", t0 + seconds(6)).role, Role::kNone);
  EXPECT_EQ(lookups, 2);
  EXPECT_EQ(verifier->Verify("mkb_other", t0 + seconds(6)).role, Role::kNone);
  EXPECT_EQ(verifier->Verify("mkb_other", t0 + seconds(6)).role, Role::kNone);
  EXPECT_EQ(lookups, 4) << "unknown tokens are looked up on every miss";
}

TEST(TokenVerifierTest, ALibraryLookupDoesNotHoldUpCachedTokens) {
  std::promise<void> lookup_started, other_checked;
  std::future<void> lookup_started_future = lookup_started.get_future();
  std::future<void> other_checked_future = other_checked.get_future();
  std::atomic<bool> waited_in_vain{false};
  auto verifier = TokenVerifier::FromLibrary([&](const std::string& hash) -> Result<TokenRecord> {
    const TokenRecord record{
        .id = 2, .name = "pool", .role = "reader", .token_hash = hash, .created_at = ""};
    // The slow lookup: it waits until the other thread has checked its (cached) token. Were
    // the lookup run under the verifier's lock, that check could not finish: bounded wait.
    if (hash == HashToken("mkb_slow")) {
      lookup_started.set_value();
      if (other_checked_future.wait_for(seconds(20)) != std::future_status::ready) {
        waited_in_vain = true;
      }
    }
    return record;
  });
  const Clock::time_point t0 = Clock::now();
  ASSERT_EQ(verifier->Verify("mkb_fast", t0).role, Role::kReader);  // now cached
  std::thread slow([&] { EXPECT_EQ(verifier->Verify("mkb_slow", t0).role, Role::kReader); });
  // (No ASSERT while the thread runs: a joinable thread left behind would abort the binary.)
  const bool started = lookup_started_future.wait_for(seconds(20)) == std::future_status::ready;
  EXPECT_TRUE(started) << "the library lookup never ran";
  if (started) {
    EXPECT_EQ(verifier->Verify("mkb_fast", t0 + seconds(1)).role, Role::kReader);
  }
  other_checked.set_value();
  slow.join();
  EXPECT_FALSE(waited_in_vain) << "the cached check waited for the library lookup";
}

}  // namespace
}  // namespace motionkb
