// Pages of a listing (ListRuns, ListModels): entries in ascending key order after the
// request's page_token, cut at page_size entries or wire::kListPageBytes.
#pragma once

#include <google/protobuf/repeated_ptr_field.h>

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "wire/limits.h"

namespace luxpose::server {

// The page a request asks for: entries whose key is above `after`, at most `size`.
struct PageRequest {
  int64_t after = 0;
  int size = 0;
};

// page_size 0 asks for as many entries as fit, one above wire::kMaxPageSize for that
// many. INVALID_ARGUMENT for a negative page_size or a token this server did not hand
// out (a token is the key of a page's last entry, in decimal).
Result<PageRequest> ParsePage(int page_size, const std::string& page_token);

// Appends to `out` the entries of `items` (ascending by `key`) that `page` asks for,
// converted by `convert`, while they fit; returns the next page's token, "" at the end.
// The tag and length of an entry in its repeated field: at most 1 + 5 bytes.
inline constexpr size_t kEntryOverheadBytes = 6;

template <typename Item, typename Key, typename Convert, typename Proto>
std::string FillPage(const std::vector<Item>& items, const PageRequest& page, Key key,
                     Convert convert, google::protobuf::RepeatedPtrField<Proto>* out) {
  size_t bytes = 0;
  int64_t last = 0;
  for (const Item& item : items) {
    if (key(item) <= page.after) continue;
    if (out->size() >= page.size) return std::to_string(last);
    Proto* p = out->Add();
    convert(item, p);
    bytes += p->ByteSizeLong() + kEntryOverheadBytes;
    if (bytes > wire::kListPageBytes && out->size() > 1) {
      out->RemoveLast();
      return std::to_string(last);
    }
    last = key(item);
  }
  return "";
}

}  // namespace luxpose::server
