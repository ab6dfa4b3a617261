// Gate: who is calling, and may they. Every RPC handler asks it first.
//
// Without a token table the server is open (it then listens on loopback only, see
// main). With one, a call must carry `authorization: Bearer <token>`. Thread-safe.
#pragma once

#include <grpcpp/server_context.h>

#include <memory>
#include <string>

#include "server/domain/cameras.h"
#include "server/grpc/auth.h"

namespace luxpose::server {

class Gate {
 public:
  // `cameras` (their cells) must outlive the Gate.
  Gate(Cameras& cameras, std::shared_ptr<const TokenTable> tokens)
      : cameras_(cameras), tokens_(std::move(tokens)) {}

  bool open() const { return tokens_ == nullptr; }
  // UNAUTHENTICATED without a known token; PERMISSION_DENIED when the token may not do
  // `what` to `camera_id` (its cell is looked up) or, for a call about no one camera,
  // in `cell`.
  Status Check(const grpc::ServerContextBase* ctx, Permission what,
               const std::string& camera_id, const std::string& cell = "") const;
  // UNAUTHENTICATED without a known token; any role passes.
  Status CheckAuthenticated(const grpc::ServerContextBase* ctx) const {
    if (open()) return Status::Ok();
    return Authenticate(ctx).status();
  }
  // Who the caller is, for records (who set what): its token's name, or "open" on a
  // server without tokens; call after a successful Check.
  std::string CallerName(const grpc::ServerContextBase* ctx) const;
  // The cells the caller may see (empty: all); call after a successful Check.
  std::vector<std::string> VisibleCells(const grpc::ServerContextBase* ctx) const;

 private:
  Result<const Principal*> Authenticate(const grpc::ServerContextBase* ctx) const;

  Cameras& cameras_;
  std::shared_ptr<const TokenTable> tokens_;
};

}  // namespace luxpose::server
