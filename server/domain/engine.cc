#include "server/domain/engine.h"

#include "storage/database.h"

namespace luxpose::server {

Engine::Engine(EngineOptions options, std::unique_ptr<storage::Store> store,
               EngineObserver* observer)
    : options_(std::move(options)),
      store_(std::move(store)),
      observer_(observer ? *observer : no_observer_),
      versions_(*store_, observer_, [this](const std::string& c) { ForgetCaches(c); }),
      extrinsics_(*store_, versions_.events()),
      cameras_(*store_, versions_, observer_,
               {options_.max_samples_per_run, options_.max_listed_errors}),
      training_(*store_, versions_, cameras_, observer_, options_.server_build),
      predictor_(*store_, versions_, extrinsics_, observer_, options_.frame_limits),
      monitor_(*store_, versions_, extrinsics_, cameras_, observer_) {}

Engine::~Engine() = default;

Result<std::unique_ptr<Engine>> Engine::Open(const EngineOptions& options,
                                             EngineObserver* observer) {
  LUXPOSE_ASSIGN_OR_RETURN(auto store, storage::Store::Open(options.db_path));
  std::unique_ptr<Engine> engine(new Engine(options, std::move(store), observer));
  LUXPOSE_RETURN_IF_ERROR(engine->versions_.LoadServing());
  LUXPOSE_RETURN_IF_ERROR(engine->extrinsics_.LoadAll());
  engine->cameras_.ReportStoredCounts();
  if (storage::Database::IsPostgresUrl(options.db_path)) {
    engine->replicas_ = std::make_unique<ReplicaSource>(
        options.db_path, *engine->store_, engine->versions_, engine->extrinsics_,
        engine->observer_);
  }
  return engine;
}

void Engine::ForgetCaches(const std::string& camera_id) {
  extrinsics_.Forget(camera_id);
  predictor_.Forget(camera_id);
  cameras_.Forget(camera_id);
}

}  // namespace luxpose::server
