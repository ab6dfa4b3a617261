// ModelEvents: a fan-out of model-version and alias changes to the WatchModels streams.
//
// Thread-safe. Publishing never blocks on a slow subscriber: each subscription has its
// own queue, and Close ends them all (at shutdown).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace luxpose::server {

struct ModelEvent {
  // Numbered as luxpose.v1.ModelEvent.Kind.
  enum Kind {
    kAliasCurrent = 1,
    kAliasMoved,
    kVersionCreated,
    kVersionDeleted,
    kCameraDeleted,
    kSynced
  };
  Kind kind = kAliasMoved;
  std::string camera_id;
  std::string alias;
  int64_t version = 0;
  int64_t previous_version = 0;
  int64_t at_unix_ms = 0;
};

class ModelEvents {
 public:
  class Subscription {
   public:
    // The next event within `wait`; false on timeout or once closed (see closed()).
    bool Next(ModelEvent* event, std::chrono::milliseconds wait);
    bool closed() const;

   private:
    friend class ModelEvents;
    mutable std::mutex mu_;
    std::condition_variable cv_;
    std::deque<ModelEvent> queue_;
    bool closed_ = false;
  };

  std::shared_ptr<Subscription> Subscribe();
  // Stamps the time when the event has none.
  void Publish(ModelEvent event);
  void Close();

 private:
  std::mutex mu_;
  std::vector<std::weak_ptr<Subscription>> subscribers_;
  bool closed_ = false;
};

}  // namespace luxpose::server
