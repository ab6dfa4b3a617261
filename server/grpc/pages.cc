#include "server/grpc/pages.h"

#include <charconv>
#include <limits>

#include "common/text.h"
#include "model/camera.h"

namespace luxpose::server {

namespace {

Status BadToken(const std::string& page_token) {
  return InvalidArgument("page_token " + Quoted(page_token) +
                         " is not one this server handed out; accepted: empty for the "
                         "first page, or a response's next_page_token");
}

Result<int> PageSize(int page_size) {
  if (page_size < 0) {
    return InvalidArgument("page_size " + std::to_string(page_size) +
                           " is negative; accepted: 0 (as many as fit) to " +
                           std::to_string(wire::kMaxPageSize));
  }
  return page_size == 0 ? std::numeric_limits<int>::max()
                        : std::min(page_size, wire::kMaxPageSize);
}

}  // namespace

Result<NamePageRequest> ParseNamePage(int page_size, const std::string& page_token) {
  NamePageRequest page;
  LUXPOSE_ASSIGN_OR_RETURN(page.size, PageSize(page_size));
  if (!page_token.empty() && !ValidateId("page_token", page_token).ok())
    return BadToken(page_token);
  page.after = page_token;
  return page;
}

Result<PageRequest> ParsePage(int page_size, const std::string& page_token) {
  PageRequest page;
  LUXPOSE_ASSIGN_OR_RETURN(page.size, PageSize(page_size));
  if (page_token.empty()) return page;
  const char* end = page_token.data() + page_token.size();
  auto [ptr, ec] = std::from_chars(page_token.data(), end, page.after);
  if (ec != std::errc() || ptr != end || page.after < 0) return BadToken(page_token);
  return page;
}

}  // namespace luxpose::server
