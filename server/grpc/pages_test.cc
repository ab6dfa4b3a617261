// ParsePage and FillPage: pages of a listing by count, by bytes, and by token.
#include "server/grpc/pages.h"

#include <gtest/gtest.h>

#include "luxpose/v1/run.pb.h"

namespace luxpose::server {
namespace {

struct Entry {
  int64_t id;
  size_t note_bytes;
};

// Ids 1..n, each with a note of `note_bytes`.
std::vector<Entry> Entries(int n, size_t note_bytes) {
  std::vector<Entry> out;
  for (int i = 1; i <= n; ++i) out.push_back({i, note_bytes});
  return out;
}

std::string Fill(const std::vector<Entry>& items, const PageRequest& page,
                 v1::ListRunsResponse* resp) {
  return FillPage(
      items, page, [](const Entry& e) { return e.id; },
      [](const Entry& e, v1::Run* p) {
        p->set_id(e.id);
        p->set_note(std::string(e.note_bytes, 'n'));
      },
      resp->mutable_runs());
}

// Every id of `items`, walking the pages from the first.
std::vector<int64_t> Walk(const std::vector<Entry>& items, int page_size, int* pages) {
  std::vector<int64_t> ids;
  std::string token;
  *pages = 0;
  do {
    auto page = ParsePage(page_size, token);
    EXPECT_TRUE(page.ok()) << page.status().message();
    v1::ListRunsResponse resp;
    token = Fill(items, *page, &resp);
    EXPECT_LE(resp.ByteSizeLong(), wire::kListPageBytes);
    for (const auto& r : resp.runs()) ids.push_back(r.id());
    ++*pages;
  } while (!token.empty() && *pages < 1000);
  return ids;
}

TEST(PagesTest, EverythingThatFitsComesInOnePageWithoutToken) {
  int pages = 0;
  auto ids = Walk(Entries(50, 10), 0, &pages);
  EXPECT_EQ(pages, 1);
  EXPECT_EQ(ids.size(), 50u);
}

TEST(PagesTest, PageSizeCutsPagesAndTheTokensWalkEveryEntryOnce) {
  int pages = 0;
  auto ids = Walk(Entries(25, 10), 10, &pages);
  EXPECT_EQ(pages, 3);
  ASSERT_EQ(ids.size(), 25u);
  for (size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], static_cast<int64_t>(i + 1));
}

TEST(PagesTest, BytesCutPagesBelowTheBudget) {
  // 4,000 entries of ~1 KB: about 4 MB, more than one page may hold.
  int pages = 0;
  auto ids = Walk(Entries(4000, 1024), 0, &pages);
  EXPECT_EQ(pages, 2);
  EXPECT_EQ(ids.size(), 4000u);
}

TEST(PagesTest, EntriesAfterTheTokenOnly) {
  v1::ListRunsResponse resp;
  auto page = ParsePage(0, "20");
  ASSERT_TRUE(page.ok());
  EXPECT_EQ(Fill(Entries(25, 1), *page, &resp), "");
  ASSERT_EQ(resp.runs_size(), 5);
  EXPECT_EQ(resp.runs(0).id(), 21);
}

TEST(PagesTest, LargePageSizesAreCappedAndBadRequestsRefused) {
  EXPECT_EQ(ParsePage(5000, "")->size, wire::kMaxPageSize);
  for (auto [size, token] : {std::pair{-1, ""}, {0, "abc"}, {0, "-3"}, {0, "12x"}}) {
    auto page = ParsePage(size, token);
    ASSERT_FALSE(page.ok()) << size << " " << token;
    EXPECT_EQ(page.status().code(), Code::kInvalidArgument);
  }
  EXPECT_NE(ParsePage(0, std::string(5000, '9')).status().message().find("characters)"),
            std::string::npos);
}

}  // namespace
}  // namespace luxpose::server
