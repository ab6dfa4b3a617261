// Pages of a listing (ListRuns, ListModels, ListCameras): entries in ascending key order
// after the request's page_token, cut at page_size entries or wire::kListPageBytes.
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

// A page of a listing keyed by name (ListCameras): entries whose name is above `after`.
struct NamePageRequest {
  std::string after;
  int size = 0;
};

// page_size 0 asks for as many entries as fit, one above wire::kMaxPageSize for that
// many. INVALID_ARGUMENT for a negative page_size or a token this server did not hand
// out (a token is the key of a page's last entry, in decimal).
Result<PageRequest> ParsePage(int page_size, const std::string& page_token);
// The same for a listing keyed by id: a token is the id of a page's last entry.
Result<NamePageRequest> ParseNamePage(int page_size, const std::string& page_token);

// Appends to `out` the entries of `items` (ascending by `key`) that `page` asks for,
// converted by `convert`, while they fit; returns the next page's token, "" at the end.
// The tag and length of an entry in its repeated field: at most 1 + 5 bytes.
inline constexpr size_t kEntryOverheadBytes = 6;

// The entries of `items` that `after` accepts (those past the page token, in the
// listing's order), converted by `convert` into `out` while at most `size` and
// wire::kListPageBytes fit; returns the next page's token (`token` of the last entry
// sent), "" at the end.
template <typename Item, typename After, typename Token, typename Convert, typename Proto>
std::string FillPageAfter(const std::vector<Item>& items, int size, After after,
                          Token token, Convert convert,
                          google::protobuf::RepeatedPtrField<Proto>* out) {
  size_t bytes = 0;
  const Item* last = nullptr;
  for (const Item& item : items) {
    if (!after(item)) continue;
    if (out->size() >= size) return token(*last);
    Proto* p = out->Add();
    convert(item, p);
    bytes += p->ByteSizeLong() + kEntryOverheadBytes;
    if (bytes > wire::kListPageBytes && out->size() > 1) {
      out->RemoveLast();
      return token(*last);
    }
    last = &item;
  }
  return "";
}

template <typename Item, typename Key, typename Convert, typename Proto>
std::string FillPage(const std::vector<Item>& items, const PageRequest& page, Key key,
                     Convert convert, google::protobuf::RepeatedPtrField<Proto>* out) {
  return FillPageAfter(
      items, page.size, [&](const Item& item) { return key(item) > page.after; },
      [&](const Item& item) { return std::to_string(key(item)); }, convert, out);
}

}  // namespace luxpose::server
