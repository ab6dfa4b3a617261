#include "client/client.h"

#include <google/protobuf/util/json_util.h>
#include <grpcpp/generic/generic_stub.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "client/proto_json.h"
#include "formats/csv.h"
#include "google/rpc/error_info.pb.h"
#include "google/rpc/status.pb.h"
#include "wire/limits.h"
#include "wire/sample.h"

namespace luxpose {

namespace {

// The ErrorInfo of a failed call's details (grpc-status-details-bin), if it has one.
std::optional<ErrorInfo> ErrorInfoOf(const grpc::Status& s) {
  google::rpc::Status details;
  if (s.error_details().empty() || !details.ParseFromString(s.error_details()))
    return std::nullopt;
  for (const google::protobuf::Any& any : details.details()) {
    google::rpc::ErrorInfo info;
    if (!any.UnpackTo(&info)) continue;
    ErrorInfo out{info.reason(), {}};
    for (const auto& [key, value] : info.metadata())
      out.metadata.emplace_back(key, value);
    // The wire's map has no order: the refusal's own first, the rest by name.
    static const std::vector<std::string> kFirst = {
        "axis", "value", "lo", "hi", "version", "range", "index", "marker"};
    auto rank = [](const std::string& key) {
      return std::find(kFirst.begin(), kFirst.end(), key) - kFirst.begin();
    };
    std::sort(
        out.metadata.begin(), out.metadata.end(), [&](const auto& a, const auto& b) {
          return std::pair(rank(a.first), a.first) < std::pair(rank(b.first), b.first);
        });
    return out;
  }
  return std::nullopt;
}

}  // namespace

Status FromGrpc(const grpc::Status& s) {
  if (s.ok()) return Status::Ok();
  const Code code = static_cast<Code>(s.error_code());
  if (auto info = ErrorInfoOf(s))
    return Status(code, s.error_message(), std::move(*info));
  return Status(code, s.error_message());
}

namespace {

// Calls a unary method of a stub and wraps the answer.
template <typename Resp, typename Fn>
Result<Resp> Call(Fn&& fn) {
  Resp resp;
  grpc::Status s = fn(&resp);
  if (!s.ok()) return FromGrpc(s);
  return resp;
}

// Calls a paged list method (`fn` sends `req`) until its last page: one response that
// holds every page's entries (`field` of each).
template <typename Resp, typename Req, typename Field, typename Fn>
Result<Resp> AllPages(Req& req, Field field, Fn&& fn) {
  Resp all;
  do {
    LUXPOSE_ASSIGN_OR_RETURN(Resp page, Call<Resp>(fn));
    for (auto& entry : *field(page)) *field(all)->Add() = std::move(entry);
    req.set_page_token(page.next_page_token());
  } while (!req.page_token().empty());
  return all;
}

}  // namespace

namespace {

std::shared_ptr<grpc::ChannelCredentials> ChannelCredentials(const ClientOptions& o) {
  if (o.tls_ca.empty() && o.tls_cert.empty()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = o.tls_ca;
  ssl.pem_cert_chain = o.tls_cert;
  ssl.pem_private_key = o.tls_key;
  return grpc::SslCredentials(ssl);
}

}  // namespace

// Calls spread over every address the target resolves to (round_robin), and the
// idempotent ones (Predict and reads) are retried on UNAVAILABLE, up to 5 attempts:
// a replica that dies or drains costs a retry on another, not a failed call.
static std::string ServiceConfig() {
  struct Method {
    const char* service;
    const char* method;
  };
  const Method idempotent[] = {
      {"luxpose.v1.PredictionService", "Predict"},
      {"luxpose.v1.PredictionService", "PredictBatch"},
      {"luxpose.v1.PredictionService", "PredictFrame"},
      {"luxpose.v1.CalibrationService", "GetCamera"},
      {"luxpose.v1.CalibrationService", "ListCameras"},
      {"luxpose.v1.CalibrationService", "ListRuns"},
      {"luxpose.v1.CalibrationService", "Detect"},
      {"luxpose.v1.CalibrationService", "GetExtrinsics"},
      {"luxpose.v1.CalibrationService", "ListExtrinsics"},
      {"luxpose.v1.ModelService", "GetModel"},
      {"luxpose.v1.ModelService", "ListModels"},
      {"luxpose.v1.ModelService", "GetReport"},
      {"luxpose.v1.MonitoringService", "Drift"},
      {"luxpose.v1.MonitoringService", "Compare"},
      {"grpc.health.v1.Health", "Check"},
  };
  nlohmann::json names = nlohmann::json::array();
  for (const Method& m : idempotent)
    names.push_back({{"service", m.service}, {"method", m.method}});
  nlohmann::json config = {
      {"loadBalancingConfig", {{{"round_robin", nlohmann::json::object()}}}},
      {"methodConfig",
       {{{"name", names},
         {"retryPolicy",
          {{"maxAttempts", 5},
           {"initialBackoff", "0.01s"},
           {"maxBackoff", "0.3s"},
           {"backoffMultiplier", 2},
           {"retryableStatusCodes", {"UNAVAILABLE"}}}}}}}};
  return config.dump();
}

static grpc::ChannelArguments ChannelArguments(const ClientOptions& o) {
  grpc::ChannelArguments args;
  if (!o.tls_server_name.empty()) args.SetSslTargetNameOverride(o.tls_server_name);
  args.SetServiceConfigJSON(ServiceConfig());
  return args;
}

Client::Client(ClientOptions options)
    : options_(std::move(options)),
      channel_(grpc::CreateCustomChannel(options_.target, ChannelCredentials(options_),
                                         ChannelArguments(options_))),
      calibration_(v1::CalibrationService::NewStub(channel_)),
      models_(v1::ModelService::NewStub(channel_)),
      prediction_(v1::PredictionService::NewStub(channel_)),
      monitoring_(v1::MonitoringService::NewStub(channel_)) {}

std::unique_ptr<grpc::ClientContext> Client::Context() const {
  auto ctx = std::make_unique<grpc::ClientContext>();
  ctx->set_deadline(std::chrono::system_clock::now() + options_.timeout);
  if (!options_.token.empty())
    ctx->AddMetadata("authorization", "Bearer " + options_.token);
  return ctx;
}

Result<v1::Camera> Client::RegisterCamera(const v1::RegisterCameraRequest& req) {
  return Call<v1::Camera>(
      [&](auto* r) { return calibration_->RegisterCamera(Context().get(), req, r); });
}

Result<v1::Camera> Client::GetCamera(const std::string& camera_id) {
  v1::GetCameraRequest req;
  req.set_camera_id(camera_id);
  return Call<v1::Camera>(
      [&](auto* r) { return calibration_->GetCamera(Context().get(), req, r); });
}

Result<v1::ListCamerasResponse> Client::ListCameras(const std::string& cell_id) {
  v1::ListCamerasRequest req;
  req.set_cell_id(cell_id);
  return AllPages<v1::ListCamerasResponse>(
      req, [](auto& r) { return r.mutable_cameras(); },
      [&](auto* r) { return calibration_->ListCameras(Context().get(), req, r); });
}

Result<v1::DeleteCameraResponse> Client::DeleteCamera(const std::string& camera_id) {
  v1::DeleteCameraRequest req;
  req.set_camera_id(camera_id);
  return Call<v1::DeleteCameraResponse>(
      [&](auto* r) { return calibration_->DeleteCamera(Context().get(), req, r); });
}

namespace {

// The closing message of an upload of `samples` samples: the run is complete.
v1::UploadRunRequest EndOf(size_t samples) {
  v1::UploadRunRequest end;
  end.mutable_end()->set_samples_sent(static_cast<int64_t>(samples));
  return end;
}

}  // namespace

Result<v1::UploadRunResponse> Client::UploadRun(const v1::RunHeader& header,
                                                const std::vector<Sample>& samples) {
  auto ctx = Context();
  v1::UploadRunResponse resp;
  auto writer = calibration_->UploadRun(ctx.get(), &resp);
  v1::UploadRunRequest msg;
  *msg.mutable_header() = header;
  bool open = writer->Write(msg);
  for (size_t i = 0; open && i < samples.size(); i += options_.upload_batch) {
    msg.Clear();
    auto* batch = msg.mutable_samples();
    for (size_t j = i; j < std::min(samples.size(), i + options_.upload_batch); ++j) {
      wire::ToProto(samples[j], batch->add_samples());
    }
    open = writer->Write(msg);
  }
  if (open) writer->Write(EndOf(samples.size()));
  writer->WritesDone();
  grpc::Status s = writer->Finish();
  if (!s.ok()) return FromGrpc(s);
  return resp;
}

Result<v1::Frame> FrameFromFile(const std::string& path) {
  LUXPOSE_ASSIGN_OR_RETURN(auto bytes, ReadFile(path));
  v1::Frame frame;
  frame.set_encoded(std::move(bytes));
  return frame;
}

Result<v1::UploadRunResponse> Client::UploadFrameRun(const v1::RunHeader& header,
                                                     const std::vector<FrameStop>& stops,
                                                     const UploadProgress& on_sent) {
  auto ctx = Context();
  v1::UploadRunResponse resp;
  auto writer = calibration_->UploadRun(ctx.get(), &resp);
  v1::UploadRunRequest msg;
  *msg.mutable_header() = header;
  bool open = writer->Write(msg);
  for (size_t i = 0; open && i < stops.size(); ++i) {
    const FrameStop& stop = stops[i];
    msg.Clear();
    v1::Sample* p = msg.mutable_samples()->add_samples();
    wire::ToProto(stop.truth, p);  // the pose is measured by the server: x, y, z are 0
    p->set_source(SourceOf(stop));
    for (const std::string& path : stop.frame_paths) {
      auto frame = FrameFromFile(path);
      if (!frame.ok()) {
        ctx->TryCancel();
        writer->Finish();
        return frame.status();
      }
      *p->add_frames() = std::move(frame).value();
    }
    open = writer->Write(msg);
    if (open && on_sent) on_sent(i + 1, stops.size());
  }
  if (open) writer->Write(EndOf(stops.size()));
  writer->WritesDone();
  grpc::Status s = writer->Finish();
  if (!s.ok()) return FromGrpc(s);
  return resp;
}

Result<v1::ListRunsResponse> Client::ListRuns(const std::string& camera_id) {
  v1::ListRunsRequest req;
  req.set_camera_id(camera_id);
  return AllPages<v1::ListRunsResponse>(
      req, [](auto& r) { return r.mutable_runs(); },
      [&](auto* r) { return calibration_->ListRuns(Context().get(), req, r); });
}

Result<v1::ExtrinsicsResponse> Client::SetExtrinsics(
    const v1::SetExtrinsicsRequest& req) {
  return Call<v1::ExtrinsicsResponse>(
      [&](auto* r) { return calibration_->SetExtrinsics(Context().get(), req, r); });
}

Result<v1::ExtrinsicsResponse> Client::GetExtrinsics(const std::string& camera_id) {
  v1::ExtrinsicsRequest req;
  req.set_camera_id(camera_id);
  return Call<v1::ExtrinsicsResponse>(
      [&](auto* r) { return calibration_->GetExtrinsics(Context().get(), req, r); });
}

Result<v1::ExtrinsicsHistory> Client::ListExtrinsics(const std::string& camera_id) {
  v1::ExtrinsicsRequest req;
  req.set_camera_id(camera_id);
  return Call<v1::ExtrinsicsHistory>(
      [&](auto* r) { return calibration_->ListExtrinsics(Context().get(), req, r); });
}

Result<v1::ExtrinsicsResponse> Client::RollbackExtrinsics(const std::string& camera_id) {
  v1::ExtrinsicsRequest req;
  req.set_camera_id(camera_id);
  return Call<v1::ExtrinsicsResponse>(
      [&](auto* r) { return calibration_->RollbackExtrinsics(Context().get(), req, r); });
}

Result<v1::DeleteRunResponse> Client::DeleteRun(const std::string& camera_id,
                                                int64_t run_id) {
  v1::DeleteRunRequest req;
  req.set_camera_id(camera_id);
  req.set_run_id(run_id);
  return Call<v1::DeleteRunResponse>(
      [&](auto* r) { return calibration_->DeleteRun(Context().get(), req, r); });
}

Result<v1::ModelVersion> Client::Train(const v1::TrainRequest& req) {
  return Call<v1::ModelVersion>(
      [&](auto* r) { return models_->Train(Context().get(), req, r); });
}

Result<v1::ListModelsResponse> Client::ListModels(const std::string& camera_id) {
  v1::ListModelsRequest req;
  req.set_camera_id(camera_id);
  return AllPages<v1::ListModelsResponse>(
      req, [](auto& r) { return r.mutable_versions(); },
      [&](auto* r) { return models_->ListModels(Context().get(), req, r); });
}

Result<v1::ModelVersion> Client::GetModel(const std::string& camera_id, int64_t version) {
  v1::GetModelRequest req;
  req.set_camera_id(camera_id);
  req.set_version(version);
  return Call<v1::ModelVersion>(
      [&](auto* r) { return models_->GetModel(Context().get(), req, r); });
}

Result<v1::ReportResponse> Client::GetReport(const std::string& camera_id,
                                             int64_t version) {
  v1::ReportRequest req;
  req.set_camera_id(camera_id);
  req.set_version(version);
  return Call<v1::ReportResponse>(
      [&](auto* r) { return models_->GetReport(Context().get(), req, r); });
}

Status Client::DeleteModel(const std::string& camera_id, int64_t version) {
  v1::DeleteModelRequest req;
  req.set_camera_id(camera_id);
  req.set_version(version);
  v1::DeleteModelResponse resp;
  return FromGrpc(models_->DeleteModel(Context().get(), req, &resp));
}

Result<v1::AliasState> Client::ActivateModel(const std::string& camera_id,
                                             int64_t version, const std::string& alias) {
  v1::ActivateModelRequest req;
  req.set_camera_id(camera_id);
  req.set_version(version);
  req.set_alias(alias);
  return Call<v1::AliasState>(
      [&](auto* r) { return models_->ActivateModel(Context().get(), req, r); });
}

Result<v1::AliasState> Client::RollbackModel(const std::string& camera_id,
                                             const std::string& alias) {
  v1::RollbackModelRequest req;
  req.set_camera_id(camera_id);
  req.set_alias(alias);
  return Call<v1::AliasState>(
      [&](auto* r) { return models_->RollbackModel(Context().get(), req, r); });
}

Result<v1::ModelVersion> Client::ImportModel(const std::string& camera_id,
                                             const v1::ModelVersion& model,
                                             bool activate) {
  v1::ImportModelRequest req;
  req.set_camera_id(camera_id);
  *req.mutable_model() = model;
  req.set_activate(activate);
  return Call<v1::ModelVersion>(
      [&](auto* r) { return models_->ImportModel(Context().get(), req, r); });
}

std::string ModelToJson(const v1::ModelVersion& model) {
  google::protobuf::util::JsonPrintOptions options = ProtoJsonOptions();
  options.add_whitespace = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(model, &out, options);
  return out;
}

Result<v1::ModelVersion> ModelFromJson(const std::string& text) {
  v1::ModelVersion model;
  auto status = google::protobuf::util::JsonStringToMessage(text, &model);
  if (!status.ok()) {
    return InvalidArgument("not a model version exported by luxpose: " +
                           std::string(status.message()));
  }
  return model;
}

Result<v1::Prediction> Client::Predict(const v1::PredictRequest& req) {
  return Call<v1::Prediction>(
      [&](auto* r) { return prediction_->Predict(Context().get(), req, r); });
}

Result<v1::VerifyResponse> Client::Verify(const v1::VerifyRequest& req) {
  return Call<v1::VerifyResponse>(
      [&](auto* r) { return monitoring_->Verify(Context().get(), req, r); });
}

Result<v1::DriftResponse> Client::Drift(const std::string& camera_id,
                                        int64_t since_unix) {
  v1::DriftRequest req;
  req.set_camera_id(camera_id);
  req.set_since_unix(since_unix);
  return Call<v1::DriftResponse>(
      [&](auto* r) { return monitoring_->Drift(Context().get(), req, r); });
}

Result<v1::CompareResponse> Client::Compare(const v1::CompareRequest& req) {
  return Call<v1::CompareResponse>(
      [&](auto* r) { return monitoring_->Compare(Context().get(), req, r); });
}

Result<v1::UploadRunResponse> Client::RunFromVerifications(
    const v1::RunFromVerificationsRequest& req) {
  return Call<v1::UploadRunResponse>([&](auto* r) {
    return monitoring_->RunFromVerifications(Context().get(), req, r);
  });
}

Result<v1::PredictBatchResponse> Client::PredictBatch(
    const v1::PredictBatchRequest& req) {
  if (req.measurements_size() <= wire::kMaxBatchMeasurements) {
    return Call<v1::PredictBatchResponse>(
        [&](auto* r) { return prediction_->PredictBatch(Context().get(), req, r); });
  }
  // More than one request may carry: batches of the most the server takes, all answered
  // by the version that answered the first.
  v1::PredictBatchResponse all;
  v1::PredictBatchRequest part = req;
  const auto& ms = req.measurements();
  for (int start = 0; start < ms.size(); start += wire::kMaxBatchMeasurements) {
    int end = std::min(ms.size(), start + wire::kMaxBatchMeasurements);
    part.mutable_measurements()->Assign(ms.begin() + start, ms.begin() + end);
    LUXPOSE_ASSIGN_OR_RETURN(auto r, Call<v1::PredictBatchResponse>([&](auto* out) {
                               return prediction_->PredictBatch(Context().get(), part,
                                                                out);
                             }));
    if (start == 0 && r.predictions_size() > 0) {
      part.set_version(r.predictions(0).version());
      part.clear_alias();
    }
    for (auto& p : *r.mutable_predictions()) *all.add_predictions() = std::move(p);
  }
  return all;
}

Result<v1::DetectResponse> Client::Detect(const std::string& camera_id,
                                          const v1::Frame& frame) {
  v1::DetectRequest req;
  req.set_camera_id(camera_id);
  *req.mutable_frame() = frame;
  return Call<v1::DetectResponse>(
      [&](auto* r) { return calibration_->Detect(Context().get(), req, r); });
}

Result<v1::FramePredictResponse> Client::PredictFrame(
    const v1::FramePredictRequest& req) {
  return Call<v1::FramePredictResponse>(
      [&](auto* r) { return prediction_->PredictFrame(Context().get(), req, r); });
}

Result<std::string> Client::Health(const std::string& service) {
  // grpc.health.v1.HealthCheckRequest is one string field (1); the response one enum
  // field (1). Encoded by hand so that no copy of health.proto is needed.
  if (service.size() > 127) return InvalidArgument("health service name is too long");
  std::string request;
  if (!service.empty()) {
    request.push_back('\x0a');
    request.push_back(static_cast<char>(service.size()));
    request += service;
  }
  grpc::Slice slice(request);
  grpc::ByteBuffer send(&slice, 1), recv;
  grpc::GenericStub stub(channel_);
  auto ctx = Context();
  grpc::CompletionQueue cq;
  auto call = stub.PrepareUnaryCall(ctx.get(), "/grpc.health.v1.Health/Check", send, &cq);
  call->StartCall();
  grpc::Status status;
  call->Finish(&recv, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  if (!status.ok()) return FromGrpc(status);
  std::vector<grpc::Slice> slices;
  recv.Dump(&slices);
  std::string bytes;
  for (const auto& s : slices)
    bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  int value = bytes.size() >= 2 && bytes[0] == '\x08' ? bytes[1] : 0;
  static const char* kNames[] = {"UNKNOWN", "SERVING", "NOT_SERVING", "SERVICE_UNKNOWN"};
  return std::string(value >= 0 && value <= 3 ? kNames[value] : "UNKNOWN");
}

}  // namespace luxpose
