// ChangeFeed: the cameras whose versions or aliases other servers changed, as
// PostgreSQL notifications on kModelsChannel (LISTEN on a connection of its own).
//
// SQLite has no feed: one file, one server. One thread uses a feed.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose::storage {

// The PostgreSQL channel on which a store announces a camera whose versions, aliases or
// extrinsics changed; the payload is the camera id.
inline constexpr const char* kModelsChannel = "luxpose_models";

class ChangeFeed {
 public:
  // Connects and listens; UNAVAILABLE when it cannot.
  static Result<std::unique_ptr<ChangeFeed>> Open(const std::string& url);
  ~ChangeFeed();
  ChangeFeed(const ChangeFeed&) = delete;
  ChangeFeed& operator=(const ChangeFeed&) = delete;

  // The camera ids notified, waiting up to `timeout` for the first (empty: none came).
  // UNAVAILABLE when the connection is lost: open a new feed, and resync everything,
  // since notifications sent meanwhile are gone.
  Result<std::vector<std::string>> Wait(std::chrono::milliseconds timeout);

 private:
  struct Connection;
  explicit ChangeFeed(std::unique_ptr<Connection> conn);
  std::unique_ptr<Connection> conn_;
};

}  // namespace luxpose::storage
