// Authentication and roles: bearer tokens, of which the server keeps only SHA-256
// hashes, each with a role and the robot cells it may act on.
//
// A TokenTable is immutable after Load; its const methods are safe from any thread.
#pragma once

#include <string>
#include <unordered_map>
#include <vector>

#include "common/status.h"

namespace luxpose::server {

enum class Role { kAdmin, kOperator, kRobot, kViewer };

// What a call needs. Cameras, uploads and training are an operator's; predictions and
// watching a robot's; verifications both's; listings anyone's.
enum class Permission {
  kRead,
  kManageCameras,
  kUpload,
  kTrain,
  kActivate,
  kPredict,
  kWatch,
  kVerify
};

const char* PermissionName(Permission p);
const char* RoleName(Role r);

struct Principal {
  std::string name;
  Role role = Role::kViewer;
  // The cells it may act on; empty: every cell.
  std::vector<std::string> cells;
};

// Lowercase hex SHA-256 of `data`.
std::string Sha256Hex(const std::string& data);

class TokenTable {
 public:
  // {"tokens": [{"name": "...", "role": "admin|operator|robot|viewer", "cells": [...],
  // "sha256": "<64 hex digits>"}]}. INVALID_ARGUMENT naming the entry otherwise.
  static Result<TokenTable> Parse(const std::string& json);
  static Result<TokenTable> Load(const std::string& path);

  // The principal of a presented token, or null.
  const Principal* Find(const std::string& token) const;
  size_t size() const { return by_hash_.size(); }

 private:
  std::unordered_map<std::string, Principal> by_hash_;
};

// OK when `who` may do `what` to a camera in `cell` ("" for a call not about one
// camera); PERMISSION_DENIED naming the permission, the camera and the cell otherwise.
Status Authorize(const Principal& who, Permission what, const std::string& camera_id,
                 const std::string& cell);

}  // namespace luxpose::server
