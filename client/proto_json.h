// The proto3 JSON mapping of a message as this client writes it (protobuf's
// MessageToJsonString with proto field names and every field printed), as a
// nlohmann::json, and the merge that adds a caller's fields to it. Pure functions: any
// thread may call them.
#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/util/json_util.h>

#include <nlohmann/json.hpp>
#include <utility>

namespace luxpose {

// The options of every proto3 JSON this client writes (luxposectl --json, `models
// export`): proto field names, and fields at their default printed too.
google::protobuf::util::JsonPrintOptions ProtoJsonOptions();

// The message's proto3 JSON mapping with the CLI's two rules: int64 and uint64 fields
// are JSON numbers (proto3 JSON parsers accept them), and a NaN or infinite double is
// null (JSON has neither).
nlohmann::json ProtoJson(const google::protobuf::Message& m);

// Merges `extra` into `base`: objects key by key, arrays of the same length element by
// element; any other value of `extra` replaces the one in `base`.
void MergeJson(nlohmann::json& base, const nlohmann::json& extra);

// ProtoJson(m) with `extra` merged in.
inline nlohmann::json ProtoJsonWith(const google::protobuf::Message& m,
                                    const nlohmann::json& extra) {
  nlohmann::json j = ProtoJson(m);
  MergeJson(j, extra);
  return j;
}

// `extra` of each element of a repeated field, as one array to merge.
template <typename Repeated, typename Extra>
nlohmann::json EachJson(const Repeated& items, Extra extra) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& item : items) out.push_back(extra(item));
  return out;
}

// null in place of a value that means nothing (an empty text, a figure of none).
inline nlohmann::json NullIf(bool none, nlohmann::json value) {
  return none ? nlohmann::json(nullptr) : std::move(value);
}

}  // namespace luxpose
