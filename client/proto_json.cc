#include "client/proto_json.h"

#include <string>

namespace luxpose {

namespace pb = google::protobuf;
using nlohmann::json;

namespace {

void ApplyRules(json& value, const pb::FieldDescriptor* f);

// The CLI's rules on one message's JSON, field by field from its descriptor.
void ApplyRules(json& object, const pb::Descriptor* d) {
  if (!object.is_object()) return;
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    auto it = object.find(f->name());
    if (it == object.end()) continue;
    if (!f->is_repeated()) {
      ApplyRules(*it, f);
      continue;
    }
    const pb::FieldDescriptor* element = f->is_map() ? f->message_type()->map_value() : f;
    for (json& v : *it) ApplyRules(v, element);  // a map's values, or the list's
  }
}

void ApplyRules(json& value, const pb::FieldDescriptor* f) {
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_INT64:
      if (value.is_string()) value = std::stoll(value.get<std::string>());
      break;
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      if (value.is_string()) value = std::stoull(value.get<std::string>());
      break;
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      if (value.is_string()) value = nullptr;  // "NaN", "Infinity", "-Infinity"
      break;
    case pb::FieldDescriptor::CPPTYPE_MESSAGE:
      ApplyRules(value, f->message_type());
      break;
    default:
      break;
  }
}

}  // namespace

pb::util::JsonPrintOptions ProtoJsonOptions() {
  pb::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  return options;
}

json ProtoJson(const pb::Message& m) {
  std::string text;
  (void)pb::util::MessageToJsonString(m, &text, ProtoJsonOptions());
  json j = json::parse(text);
  ApplyRules(j, m.GetDescriptor());
  return j;
}

void MergeJson(json& base, const json& extra) {
  if (base.is_object() && extra.is_object()) {
    for (auto it = extra.begin(); it != extra.end(); ++it) MergeJson(base[it.key()], *it);
  } else if (base.is_array() && extra.is_array() && base.size() == extra.size()) {
    for (size_t i = 0; i < extra.size(); ++i) MergeJson(base[i], extra[i]);
  } else {
    base = extra;
  }
}

}  // namespace luxpose
