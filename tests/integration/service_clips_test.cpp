// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). Clips: the list and its cursor, posting, revisions and ETags,
// the write lock held by another process, readers while a writer works, and names that are paths.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "db/frame_blob.h"
#include "db/library.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectProblem;
using testing::MarkedBvh;
using testing::ServiceTest;

TEST_F(ServiceTest, ClipListPagesWithACursorAndFilters) {
  Start();
  std::vector<std::string> names;
  std::string cursor;
  for (int page = 0; page < 5; ++page) {
    std::string url = "/v1/clips?limit=2" + (cursor.empty() ? "" : "&cursor=" + cursor);
    auto res = client_->Get(url, As("reader"));
    ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
    json body = json::parse(res->body);
    for (const json& clip : body["clips"]) names.push_back(clip["name"]);
    if (body["next_cursor"].is_null()) break;
    cursor = body["next_cursor"];
  }
  EXPECT_EQ(names, (std::vector<std::string>{"walk_a", "walk_b", "idle"}));
  auto names_of = [&](const std::string& url) {
    auto res = client_->Get(url, As("reader"));
    EXPECT_TRUE(res && res->status == 200);
    std::vector<std::string> out;
    const json body = json::parse(res->body);
    for (const json& clip : body["clips"]) out.push_back(clip["name"]);
    return out;
  };
  EXPECT_EQ(names_of("/v1/clips?group=locomotion"), (std::vector<std::string>{"walk_a", "walk_b"}));
  EXPECT_EQ(names_of("/v1/clips?tag=style=tired"), (std::vector<std::string>{"walk_b"}));
  EXPECT_EQ(names_of("/v1/clips?tag=style"), (std::vector<std::string>{"walk_a", "walk_b"}));
  EXPECT_EQ(names_of("/v1/clips?q=WALK_&tag=style=normal"), (std::vector<std::string>{"walk_a"}));
  EXPECT_TRUE(names_of("/v1/clips?group=nothing/here").empty());
  ExpectProblem(client_->Get("/v1/clips?cursor=garbage!", As("reader")), 400, "cursor");
  ExpectProblem(client_->Get("/v1/clips?limit=0", As("reader")), 400, "limit");
  ExpectProblem(client_->Get("/v1/clips?limit=100000", As("reader")), 400, "limit");
  ExpectProblem(client_->Get("/v1/clips?limit=ten", As("reader")), 400, "limit");
  ExpectProblem(client_->Get("/v1/clips?colour=red", As("reader")), 400, "colour");
}

TEST_F(ServiceTest, PostedClipIsStoredAndVisibleToTheNextRequest) {
  Start();
  auto res = client_->Post("/v1/clips?name=jog&group=locomotion/jog&tag=style=light&tag=demo",
                           As("author"), MarkedBvh(12, 4.0), "application/x-bvh");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
  json clip = json::parse(res->body);
  EXPECT_EQ(res->get_header_value("Location"), "/v1/clips/" + clip["id"].dump());
  EXPECT_EQ(res->get_header_value("ETag"), clip["etag"]);
  EXPECT_EQ(clip["frame_count"], 12);
  EXPECT_EQ(clip["tags"]["style"], "light");
  EXPECT_EQ(clip["tags"]["demo"], "");
  auto read = client_->Get("/v1/clips/jog", As("reader"));
  ASSERT_TRUE(read && read->status == 200);
  EXPECT_EQ(json::parse(read->body)["group"], "locomotion/jog");
  // The same name again is a conflict and changes nothing.
  const std::string before = Fingerprint();
  ExpectProblem(client_->Post("/v1/clips?name=jog", As("author"), MarkedBvh(3, 1), "text/plain"),
                409, "jog");
  EXPECT_EQ(Fingerprint(), before);
}

// Another process (here this test, through a connection of its own) holds the library's write
// lock: a write waits --writer-wait seconds for it, then answers 503 with Retry-After, naming
// the lock; once the lock is released the same write succeeds.
TEST_F(ServiceTest, AWriteLockHeldByAnotherProcessGivesA503WithRetryAfter) {
  Start({"--writer-wait", "1"});
  {
    auto other = Library::Open(library_, {.create_if_missing = false});
    ASSERT_TRUE(other.ok()) << other.status().ToString();
    auto held = (*other)->BeginTransaction();
    ASSERT_TRUE(held.ok()) << held.status().ToString();
    const std::string before = Fingerprint();
    auto res = client_->Post("/v1/clips?name=blocked", As("author"), MarkedBvh(5, 1.0),
                             "application/x-bvh");
    ExpectProblem(res, 503, "held the write lock for longer than 1000 ms");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->get_header_value("Retry-After"), "5");
    EXPECT_EQ(Fingerprint(), before);
  }  // the other connection rolls back and closes: the lock is free
  auto res =
      client_->Post("/v1/clips?name=blocked", As("author"), MarkedBvh(5, 1.0), "application/x-bvh");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "no response");
}

TEST_F(ServiceTest, RevisionsNeedTheCurrentETag) {
  Start();
  auto first = client_->Get("/v1/clips/walk_a", As("reader"));
  const std::string etag = first->get_header_value("ETag");
  const std::string before = Fingerprint();
  // Without If-Match: 428; with a stale one: 412; nothing changes.
  ExpectProblem(
      client_->Put("/v1/clips/walk_a", As("author"), MarkedBvh(20, 5), "application/x-bvh"), 428,
      "If-Match");
  httplib::Headers stale = As("author");
  stale.emplace("If-Match", "\"clip-1-r7\"");
  auto conflict = client_->Put("/v1/clips/walk_a", stale, MarkedBvh(20, 5), "application/x-bvh");
  ExpectProblem(conflict, 412, "revision 1");
  EXPECT_EQ(conflict->get_header_value("ETag"), etag);
  EXPECT_EQ(Fingerprint(), before);

  httplib::Headers current = As("author");
  current.emplace("If-Match", etag);
  auto saved = client_->Put("/v1/clips/walk_a", current, MarkedBvh(20, 5), "application/x-bvh");
  ASSERT_TRUE(saved && saved->status == 200) << (saved ? saved->body : "");
  json clip = json::parse(saved->body);
  EXPECT_EQ(clip["revision"], 2);
  EXPECT_EQ(clip["frame_count"], 20);
  EXPECT_EQ(clip["group"], "locomotion/walk");  // name, group and tags stay
  EXPECT_EQ(clip["tags"]["style"], "normal");
  EXPECT_NE(saved->get_header_value("ETag"), etag);
  // The next read sees the new frames.
  auto frames = client_->Get("/v1/clips/walk_a/frames?format=json&to=1", As("reader"));
  EXPECT_NEAR(json::parse(frames->body)["root_positions"][0][0].get<double>(), 5.0, 1e-6);
  // The old ETag is stale now.
  ExpectProblem(client_->Put("/v1/clips/walk_a", current, MarkedBvh(3, 6), "application/x-bvh"),
                412);
  auto revisions = client_->Get("/v1/clips/walk_a/revisions", As("reader"));
  json list = json::parse(revisions->body)["revisions"];
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0]["frame_count"], 30);
  EXPECT_TRUE(list[0]["frames_kept"].get<bool>());
  EXPECT_FALSE(list[0]["current"].get<bool>());
  EXPECT_EQ(list[1]["author"], "test-author");
  EXPECT_TRUE(list[1]["current"].get<bool>());
  // A bad body with the right ETag is a 400 naming the line, and changes nothing.
  httplib::Headers now = As("author");
  now.emplace("If-Match", saved->get_header_value("ETag"));
  const std::string after_save = Fingerprint();
  auto bad = client_->Put("/v1/clips/walk_a", now, "HIERARCHY\nROOT Hips\n{\n  OFFSET x",
                          "application/x-bvh");
  ExpectProblem(bad, 400);
  EXPECT_TRUE(json::parse(bad->body).contains("line")) << bad->body;
  EXPECT_EQ(Fingerprint(), after_save);
}

// Readers never see half a clip: every version of "shared" has 10 + r frames whose root x is
// r metres, so one response's metadata, ETag and frames must all name the same r.
TEST_F(ServiceTest, ReadersNeverSeeTornClipsWhileAWriterWorks) {
  Start({"--threads", "8"});
  ASSERT_EQ(
      client_->Post("/v1/clips?name=shared", As("author"), MarkedBvh(11, 1), "text/plain")->status,
      201);
  std::atomic<bool> stop{false};
  std::atomic<int> reads{0}, errors{0}, torn{0};
  std::atomic<int> committed_revision{1};
  std::mutex message_mutex;
  std::string first_message;
  auto fail = [&](std::atomic<int>& counter, const std::string& message) {
    ++counter;
    std::lock_guard<std::mutex> lock(message_mutex);
    if (first_message.empty()) first_message = message;
  };
  auto reader = [&](int which) {
    auto client = server_.Client();
    while (!stop) {
      const int seen_before = committed_revision.load();
      if (which % 2 == 0) {
        auto res = client->Get("/v1/clips/shared/frames?format=f32", As("reader"));
        if (!res || res->status != 200) {
          fail(errors, "frames: " + (res ? res->body : std::string("no response")));
          continue;
        }
        Clip clip;
        const std::span<const uint8_t> bytes(reinterpret_cast<const uint8_t*>(res->body.data()),
                                             res->body.size());
        if (!DecodeFrameBlob(bytes, 3, clip).ok()) {
          fail(torn, "frames do not decode");
          continue;
        }
        const int r = static_cast<int>(std::lround(clip.root_positions.front().x));
        const std::string etag = res->get_header_value("ETag");
        if (clip.frame_count() != 10 + r ||
            clip.root_positions.back().x != clip.root_positions.front().x ||
            etag.find("-r" + std::to_string(r) + "\"") == std::string::npos) {
          fail(torn, "frames of revision " + std::to_string(r) + " with " +
                         std::to_string(clip.frame_count()) + " frames, ETag " + etag);
        }
        if (r < seen_before) fail(torn, "a committed revision was not visible");
      } else {
        auto res = client->Get("/v1/clips/shared", As("reader"));
        if (!res || res->status != 200) {
          fail(errors, "clip: " + (res ? res->body : std::string("no response")));
          continue;
        }
        const json clip = json::parse(res->body);
        const int r = clip["revision"];
        if (clip["frame_count"] != 10 + r) fail(torn, "metadata of revision " + std::to_string(r));
        if (r < seen_before) fail(torn, "a committed revision was not visible");
      }
      ++reads;
    }
  };
  std::vector<std::thread> readers;
  readers.reserve(4);
  for (int i = 0; i < 4; ++i) readers.emplace_back(reader, i);
  // The writer: revisions of "shared" and imports of other clips, interleaved.
  auto writer = server_.Client();
  int writes = 0;
  std::string etag = writer->Get("/v1/clips/shared", As("reader"))->get_header_value("ETag");
  for (int r = 2; r <= 25; ++r) {
    httplib::Headers headers = As("author");
    headers.emplace("If-Match", etag);
    auto saved = writer->Put("/v1/clips/shared", headers, MarkedBvh(10 + r, r), "text/plain");
    if (!saved || saved->status != 200) {
      fail(errors, "PUT: " + (saved ? saved->body : std::string("no response")));
      break;
    }
    etag = saved->get_header_value("ETag");
    committed_revision = r;
    httplib::MultipartFormDataItems files;
    for (int f = 0; f < 4; ++f) {
      files.push_back({"file", MarkedBvh(200, f),
                       "bulk_" + std::to_string(r) + "_" + std::to_string(f) + ".bvh",
                       "application/octet-stream"});
    }
    auto imported = writer->Post("/v1/import?group=bulk", As("admin"), files);
    if (!imported || imported->status != 200) {
      fail(errors, "import: " + (imported ? imported->body : std::string("no response")));
      break;
    }
    writes += 2;
  }
  stop = true;
  for (std::thread& t : readers) t.join();
  EXPECT_EQ(errors.load(), 0) << first_message;
  EXPECT_EQ(torn.load(), 0) << first_message;
  EXPECT_EQ(writes, 48);
  EXPECT_GT(reads.load(), 50);
  auto stats = json::parse(client_->Get("/v1/stats", As("reader"))->body);
  EXPECT_EQ(stats["library"]["clips"], 3 + 1 + 24 * 4);
  EXPECT_GE(stats["requests"]["by_route"]["PUT /v1/clips/{id}"]["200"].get<int>(), 24);
}

TEST_F(ServiceTest, ClipNamesThatArePathsAndHugeKeyframeRatesAreRefused) {
  Start();
  const std::string before = Fingerprint();
  for (const std::string name : {"..%2F..%2Fx", "%2Fetc%2Fpasswd", "a%5Cb", "..", "%23"}) {
    auto res = client_->Post("/v1/clips?name=" + name, As("author"), MarkedBvh(5, 1.0),
                             "application/x-bvh");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << name << ": " << res->body;
    EXPECT_NE(res->body.find("clip name"), std::string::npos) << res->body;
  }
  // 454,545 fps: a few hundred bytes that once stored a million frames.
  json keys = {
      {"format", "motionkb-clip"},
      {"version", 1},
      {"name", "tiny"},
      {"fps", 454545},
      {"skeleton",
       {{"name", "two"},
        {"joints",
         {{{"name", "Hips"}, {"parent", nullptr}, {"offset", {0, 0.9, 0}}},
          {{"name", "Spine"}, {"parent", "Hips"}, {"offset", {0, 0.1, 0}}}}}}},
      {"keys",
       {{"duration", 2.2},
        {"root",
         {{{"t", 0}, {"position", {0, 0.9, 0}}}, {{"t", 2.2}, {"position", {1, 0.9, 0}}}}}}}};
  auto res = client_->Post("/v1/clips", As("author"), keys.dump(), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400) << res->body;
  EXPECT_NE(res->body.find("--max-fps"), std::string::npos) << res->body;
  std::string overflow = keys.dump();
  overflow.replace(overflow.find("\"fps\":454545"), 12, "\"fps\":1e309");
  res = client_->Post("/v1/clips", As("author"), overflow, "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400) << res->body;
  EXPECT_EQ(Fingerprint(), before);
}

}  // namespace
}  // namespace motionkb
