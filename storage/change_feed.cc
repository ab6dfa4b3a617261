#include "storage/change_feed.h"

#include <libpq-fe.h>
#include <poll.h>

namespace luxpose::storage {

struct ChangeFeed::Connection {
  PGconn* conn = nullptr;
  ~Connection() { PQfinish(conn); }
};

namespace {

Status Lost(PGconn* conn) {
  std::string message = conn ? PQerrorMessage(conn) : "out of memory";
  while (!message.empty() && message.back() == '\n') message.pop_back();
  return Status(Code::kUnavailable, "PostgreSQL change feed: " + message);
}

}  // namespace

ChangeFeed::ChangeFeed(std::unique_ptr<Connection> conn) : conn_(std::move(conn)) {}
ChangeFeed::~ChangeFeed() = default;

Result<std::unique_ptr<ChangeFeed>> ChangeFeed::Open(const std::string& url) {
  auto c = std::make_unique<Connection>();
  c->conn = PQconnectdb(url.c_str());
  if (c->conn == nullptr || PQstatus(c->conn) != CONNECTION_OK) return Lost(c->conn);
  PGresult* r = PQexec(c->conn, (std::string("LISTEN ") + kModelsChannel).c_str());
  bool ok = r && PQresultStatus(r) == PGRES_COMMAND_OK;
  PQclear(r);
  if (!ok) return Lost(c->conn);
  return std::unique_ptr<ChangeFeed>(new ChangeFeed(std::move(c)));
}

Result<std::vector<std::string>> ChangeFeed::Wait(std::chrono::milliseconds timeout) {
  PGconn* conn = conn_->conn;
  std::vector<std::string> cameras;
  auto drain = [&] {
    while (PGnotify* n = PQnotifies(conn)) {
      cameras.push_back(n->extra);
      PQfreemem(n);
    }
  };
  drain();  // some may have come with an earlier reply
  if (!cameras.empty()) return cameras;
  pollfd pfd{PQsocket(conn), POLLIN, 0};
  if (pfd.fd < 0) return Lost(conn);
  int ready = ::poll(&pfd, 1, static_cast<int>(timeout.count()));
  if (ready < 0) return Lost(conn);
  if (ready == 0) return cameras;
  if (PQconsumeInput(conn) == 0 || PQstatus(conn) != CONNECTION_OK) return Lost(conn);
  drain();
  return cameras;
}

}  // namespace luxpose::storage
