#include "server/grpc/auth.h"

#include <openssl/evp.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/text.h"

namespace luxpose::server {

const char* PermissionName(Permission p) {
  switch (p) {
    case Permission::kRead:
      return "read";
    case Permission::kManageCameras:
      return "manage-cameras";
    case Permission::kUpload:
      return "upload";
    case Permission::kTrain:
      return "train";
    case Permission::kActivate:
      return "activate";
    case Permission::kPredict:
      return "predict";
    case Permission::kWatch:
      return "watch";
    case Permission::kVerify:
      return "verify";
  }
  return "?";
}

const char* RoleName(Role r) {
  switch (r) {
    case Role::kAdmin:
      return "admin";
    case Role::kOperator:
      return "operator";
    case Role::kRobot:
      return "robot";
    case Role::kViewer:
      return "viewer";
  }
  return "?";
}

std::string Sha256Hex(const std::string& data) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(data.data(), data.size(), digest, &length, EVP_sha256(), nullptr);
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}

Result<TokenTable> TokenTable::Parse(const std::string& text) {
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("tokens") ||
      !doc["tokens"].is_array()) {
    return InvalidArgument("tokens file: expected {\"tokens\": [...]}");
  }
  TokenTable table;
  int index = 0;
  for (const auto& entry : doc["tokens"]) {
    std::string where = "tokens file, entry " + std::to_string(index++);
    if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string() ||
        !entry.contains("role") || !entry["role"].is_string() ||
        !entry.contains("sha256") || !entry["sha256"].is_string()) {
      return InvalidArgument(where + ": needs string fields name, role and sha256");
    }
    Principal p;
    p.name = entry["name"];
    std::string role = entry["role"];
    if (role == "admin") {
      p.role = Role::kAdmin;
    } else if (role == "operator") {
      p.role = Role::kOperator;
    } else if (role == "robot") {
      p.role = Role::kRobot;
    } else if (role == "viewer") {
      p.role = Role::kViewer;
    } else {
      return InvalidArgument(where + ": role '" + role +
                             "' is not one of admin, operator, robot, viewer");
    }
    if (entry.contains("cells")) {
      if (!entry["cells"].is_array())
        return InvalidArgument(where + ": cells must be a list");
      for (const auto& c : entry["cells"]) {
        if (!c.is_string()) return InvalidArgument(where + ": cells must be strings");
        p.cells.push_back(c);
      }
    }
    std::string hash = entry["sha256"];
    std::transform(hash.begin(), hash.end(), hash.begin(), ::tolower);
    if (hash.size() != 64 ||
        hash.find_first_not_of("0123456789abcdef") != std::string::npos) {
      return InvalidArgument(where + " ('" + p.name + "'): sha256 must be 64 hex digits");
    }
    if (!table.by_hash_.emplace(hash, std::move(p)).second) {
      return InvalidArgument(where + ": the same token hash appears twice");
    }
  }
  return table;
}

Result<TokenTable> TokenTable::Load(const std::string& path) {
  std::ifstream file(path);
  if (!file) return NotFound("cannot read tokens file '" + path + "'");
  std::stringstream text;
  text << file.rdbuf();
  return Parse(text.str());
}

const Principal* TokenTable::Find(const std::string& token) const {
  auto it = by_hash_.find(Sha256Hex(token));
  return it == by_hash_.end() ? nullptr : &it->second;
}

Status Authorize(const Principal& who, Permission what, const std::string& camera_id,
                 const std::string& cell) {
  bool allowed = false;
  switch (who.role) {
    case Role::kAdmin:
      allowed = true;
      break;
    case Role::kOperator:
      allowed = what != Permission::kPredict && what != Permission::kWatch;
      break;
    case Role::kRobot:
      allowed = what == Permission::kPredict || what == Permission::kWatch ||
                what == Permission::kVerify;
      break;
    case Role::kViewer:
      allowed = what == Permission::kRead;
      break;
  }
  auto denied = [&](const std::string& why) {
    std::string target = camera_id.empty() ? "" : " on camera " + Quoted(camera_id);
    if (!cell.empty()) target += " (cell '" + cell + "')";
    return Status(Code::kPermissionDenied,
                  "token '" + who.name + "' (" + RoleName(who.role) + ") may not " +
                      PermissionName(what) + target + ": " + why);
  };
  if (!allowed)
    return denied(std::string("the role lacks permission '") + PermissionName(what) +
                  "'");
  if (who.role != Role::kAdmin && !who.cells.empty() &&
      (!camera_id.empty() || !cell.empty()) &&
      std::find(who.cells.begin(), who.cells.end(), cell) == who.cells.end()) {
    return denied("the token is limited to other cells");
  }
  return Status::Ok();
}

}  // namespace luxpose::server
