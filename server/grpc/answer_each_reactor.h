// AnswerEachReactor: a bidirectional gRPC stream of one answer per request, in order,
// for PredictStream and EchoStream.
//
// Reading runs ahead of writing: while one answer is on its way out the next requests
// are read and answered, up to kReadAhead waiting answers, so that a client keeping
// several requests in flight has its answers sent together. The first failing request
// ends the stream with its status, after the answers before it. gRPC owns the reactor
// (it deletes itself when done); its callbacks may run on any gRPC thread.
#pragma once

#include <grpcpp/support/server_callback.h>

#include <deque>
#include <functional>
#include <mutex>

#include "luxpose/v1/prediction.pb.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

class AnswerEachReactor final
    : public grpc::ServerBidiReactor<v1::PredictRequest, v1::Prediction> {
 public:
  // Answers one request; called for each in order, never two at once.
  using AnswerFn =
      std::function<grpc::Status(const v1::PredictRequest&, v1::Prediction*)>;
  static constexpr size_t kReadAhead = 64;

  explicit AnswerEachReactor(AnswerFn answer);

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnDone() override { delete this; }

 private:
  struct Next {
    const v1::Prediction* write = nullptr;
    bool read = false;
    bool finish = false;
  };

  // What to start next; called with mu_ held. gRPC calls are started after it is
  // released (Act).
  Next Decide();
  void Act(const Next& next);

  AnswerFn answer_;
  v1::PredictRequest req_;  // only touched by the one read in flight
  std::mutex mu_;
  std::deque<v1::Prediction> answers_;  // answered, not yet written; front is writing
  bool reading_ = false;
  bool writing_ = false;
  bool input_done_ = false;
  bool finished_ = false;
  grpc::Status status_;
};

}  // namespace luxpose::server
