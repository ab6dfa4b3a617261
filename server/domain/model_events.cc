#include "server/domain/model_events.h"

#include <algorithm>

#include "common/clock.h"

namespace luxpose::server {

bool ModelEvents::Subscription::Next(ModelEvent* event, std::chrono::milliseconds wait) {
  std::unique_lock lock(mu_);
  cv_.wait_for(lock, wait, [&] { return !queue_.empty() || closed_; });
  if (queue_.empty()) return false;
  *event = std::move(queue_.front());
  queue_.pop_front();
  return true;
}

bool ModelEvents::Subscription::closed() const {
  std::lock_guard lock(mu_);
  return closed_ && queue_.empty();
}

void ModelEvents::Subscription::Push(const ModelEvent& event) {
  std::lock_guard lock(mu_);
  queue_.push_back(event);
  cv_.notify_one();
}

void ModelEvents::Subscription::Close() {
  std::lock_guard lock(mu_);
  closed_ = true;
  cv_.notify_all();
}

std::shared_ptr<ModelEvents::Subscription> ModelEvents::Subscribe() {
  auto sub = std::make_shared<Subscription>();
  std::lock_guard lock(mu_);
  if (closed_) sub->Close();
  subscribers_.push_back(sub);
  return sub;
}

void ModelEvents::Publish(ModelEvent event) {
  if (event.at_unix_ms == 0) {
    event.at_unix_ms = NowUnixMs();
  }
  std::lock_guard lock(mu_);
  std::erase_if(subscribers_, [](const auto& w) { return w.expired(); });
  for (const auto& weak : subscribers_) {
    if (auto sub = weak.lock()) sub->Push(event);
  }
}

void ModelEvents::Close() {
  std::lock_guard lock(mu_);
  closed_ = true;
  for (const auto& weak : subscribers_) {
    if (auto sub = weak.lock()) sub->Close();
  }
}

}  // namespace luxpose::server
