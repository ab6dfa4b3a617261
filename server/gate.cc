#include "server/gate.h"

namespace luxpose::server {

Result<const Principal*> Gate::Authenticate(const grpc::ServerContextBase* ctx) const {
  const auto& metadata = ctx->client_metadata();
  auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return Status(Code::kUnauthenticated,
                  "no credentials: send the metadata 'authorization: Bearer <token>'");
  }
  std::string value(it->second.data(), it->second.size());
  const std::string prefix = "Bearer ";
  if (value.rfind(prefix, 0) != 0) {
    return Status(Code::kUnauthenticated,
                  "authorization metadata is not 'Bearer <token>'");
  }
  const Principal* who = tokens_->Find(value.substr(prefix.size()));
  if (!who) return Status(Code::kUnauthenticated, "unknown token");
  return who;
}

Status Gate::Check(const grpc::ServerContextBase* ctx, Permission what,
                   const std::string& camera_id, const std::string& cell) const {
  if (open()) return Status::Ok();
  LUXPOSE_ASSIGN_OR_RETURN(auto who, Authenticate(ctx));
  std::string where = cell;
  if (!camera_id.empty() && where.empty()) where = engine_.CellOf(camera_id);
  return Authorize(*who, what, camera_id, where);
}

std::vector<std::string> Gate::VisibleCells(const grpc::ServerContextBase* ctx) const {
  if (open()) return {};
  auto who = Authenticate(ctx);
  if (!who.ok() || (*who)->role == Role::kAdmin) return {};
  return (*who)->cells;
}

}  // namespace luxpose::server
