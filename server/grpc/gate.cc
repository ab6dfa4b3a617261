#include "server/grpc/gate.h"

#include <algorithm>
#include <cctype>
#include <iterator>

namespace luxpose::server {

Result<const Principal*> Gate::Authenticate(const grpc::ServerContextBase* ctx) const {
  const auto& metadata = ctx->client_metadata();
  auto [it, end] = metadata.equal_range("authorization");
  if (it == end) {
    return Status(Code::kUnauthenticated,
                  "no credentials: send the metadata 'authorization: Bearer <token>'");
  }
  if (std::next(it) != end) {
    return Status(Code::kUnauthenticated,
                  "more than one authorization metadata entry; send exactly one "
                  "'authorization: Bearer <token>'");
  }
  std::string value(it->second.data(), it->second.size());
  // The scheme is case-insensitive (RFC 7235), the token is not.
  const std::string scheme = "bearer ";
  if (value.size() < scheme.size() ||
      !std::equal(scheme.begin(), scheme.end(), value.begin(), [](char a, char b) {
        return a == std::tolower(static_cast<unsigned char>(b));
      })) {
    return Status(Code::kUnauthenticated,
                  "authorization metadata is not 'Bearer <token>'");
  }
  const Principal* who = tokens_->Find(value.substr(scheme.size()));
  if (!who) return Status(Code::kUnauthenticated, "unknown token");
  return who;
}

Status Gate::Check(const grpc::ServerContextBase* ctx, Permission what,
                   const std::string& camera_id, const std::string& cell) const {
  if (open()) return Status::Ok();
  LUXPOSE_ASSIGN_OR_RETURN(auto who, Authenticate(ctx));
  if (camera_id.empty()) return Authorize(*who, what, camera_id, cell);
  // A camera is judged by its own cell, whatever cell the request names. One that is
  // not registered holds nothing to protect: the call goes on to say NOT_FOUND.
  std::optional<std::string> own = cameras_.CellOfKnown(camera_id);
  if (!own) return Authorize(*who, what, "", "");
  return Authorize(*who, what, camera_id, *own);
}

std::string Gate::CallerName(const grpc::ServerContextBase* ctx) const {
  if (open()) return "open";
  auto who = Authenticate(ctx);
  return who.ok() ? (*who)->name : "unknown";
}

std::vector<std::string> Gate::VisibleCells(const grpc::ServerContextBase* ctx) const {
  if (open()) return {};
  auto who = Authenticate(ctx);
  if (!who.ok() || (*who)->role == Role::kAdmin) return {};
  return (*who)->cells;
}

}  // namespace luxpose::server
