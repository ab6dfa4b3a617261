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

#include "model/model_event.h"

namespace luxpose::server {

class ModelEvents {
 public:
  // One subscriber's queue: ModelEvents pushes and closes it, the stream reads it.
  class Subscription {
   public:
    // The next event within `wait`; false on timeout or once closed (see closed()).
    bool Next(ModelEvent* event, std::chrono::milliseconds wait);
    // Closed and drained.
    bool closed() const;
    void Push(const ModelEvent& event);
    // Ends the subscription: Next returns what is queued, then false at once.
    void Close();

   private:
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
