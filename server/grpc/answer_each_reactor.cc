#include "server/grpc/answer_each_reactor.h"

namespace luxpose::server {

AnswerEachReactor::AnswerEachReactor(AnswerFn answer) : answer_(std::move(answer)) {
  reading_ = true;
  StartRead(&req_);
}

void AnswerEachReactor::OnReadDone(bool ok) {
  grpc::Status failed;
  v1::Prediction resp;
  if (ok) failed = answer_(req_, &resp);
  Next next;
  {
    std::lock_guard lock(mu_);
    reading_ = false;
    if (!ok) {
      input_done_ = true;  // the client is done (or gone)
    } else if (!failed.ok()) {
      input_done_ = true;
      status_ = failed;
    } else {
      answers_.push_back(std::move(resp));
    }
    next = Decide();
  }
  Act(next);
}

void AnswerEachReactor::OnWriteDone(bool ok) {
  Next next;
  {
    std::lock_guard lock(mu_);
    writing_ = false;
    answers_.pop_front();
    if (!ok) {
      // The client went away: nothing more can reach it.
      input_done_ = true;
      answers_.clear();
      status_ = grpc::Status(grpc::StatusCode::CANCELLED, "the client went away");
    }
    next = Decide();
  }
  Act(next);
}

AnswerEachReactor::Next AnswerEachReactor::Decide() {
  Next next;
  if (finished_) return next;
  if (!writing_ && !answers_.empty()) {
    writing_ = true;
    next.write = &answers_.front();  // a deque keeps it in place until popped
  }
  if (!reading_ && !input_done_ && answers_.size() < kReadAhead) {
    reading_ = true;
    next.read = true;
  }
  if (input_done_ && !writing_ && !reading_ && answers_.empty()) {
    finished_ = true;
    next.finish = true;
  }
  return next;
}

void AnswerEachReactor::Act(const Next& next) {
  if (next.write) StartWrite(next.write);
  if (next.read) StartRead(&req_);
  if (next.finish) Finish(status_);
}

}  // namespace luxpose::server
