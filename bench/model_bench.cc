// In-process figures of the model math and the store, each next to a baseline run in
// the same process:
//   - correction of a batch on one pinned version, as PredictBatch does it;
//   - training (TrainModel: the simple and per-range fits plus cross-validation)
//     against a naive normal-equations fit of the simple model alone;
//   - storing a run and loading a camera's samples back from a SQLite file.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <filesystem>
#include <map>

#include "bench/synthetic.h"
#include "model/correction.h"
#include "model/folds.h"
#include "model/interval.h"
#include "model/trainer.h"
#include "storage/store.h"

namespace luxpose {
namespace {

TrainOptions Options() {
  TrainOptions o;
  o.light_ranges = *LightRanges::Make({150, 185});
  return o;
}

const std::vector<Sample>& Run(size_t n) {
  static std::map<size_t, std::vector<Sample>> cache;
  auto& run = cache[n];
  if (run.empty()) run = bench::SyntheticRun(n, 3);
  return run;
}

const ModelVersion& Model() {
  static ModelVersion model = *TrainModel(Run(100'000), Options());
  return model;
}

constexpr size_t kBatch = 4096;

void BM_CorrectEach(benchmark::State& state) {
  const ModelVersion& model = Model();
  const std::vector<Sample>& run = Run(100'000);
  std::vector<double> z(kBatch);
  for (auto _ : state) {
    for (size_t i = 0; i < kBatch; ++i) {
      auto c = Correct(model, run[i].measured, false);
      z[i] = c.ok() ? c->z_mm : 0;
    }
    benchmark::DoNotOptimize(z.data());
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK(BM_CorrectEach);

void BM_Train(benchmark::State& state) {
  const auto& run = Run(static_cast<size_t>(state.range(0)));
  TrainOptions options = Options();
  for (auto _ : state) {
    auto model = TrainModel(run, options);
    if (!model.ok()) state.SkipWithError(model.status().message().c_str());
    benchmark::DoNotOptimize(model);
  }
  state.SetItemsProcessed(state.iterations() * run.size());
}
BENCHMARK(BM_Train)->Arg(1'000)->Arg(100'000)->Arg(1'000'000)->Unit(
    benchmark::kMillisecond);

// The published method alone (the camera's ranges, linear features): no candidates, no
// search; what BM_Train measured before training chose between candidates.
void BM_TrainPublished(benchmark::State& state) {
  const auto& run = Run(static_cast<size_t>(state.range(0)));
  TrainOptions options = Options();
  options.method = Method::kFixed;
  options.features = FeatureSet();
  for (auto _ : state) {
    auto model = TrainModel(run, options);
    if (!model.ok()) state.SkipWithError(model.status().message().c_str());
    benchmark::DoNotOptimize(model);
  }
  state.SetItemsProcessed(state.iterations() * run.size());
}
BENCHMARK(BM_TrainPublished)
    ->Arg(1'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);

// The interval calibration of a training's held-out residuals: every scale judged by
// fold, the served one fitted (the constant scale alone, forced, for comparison).
void BM_CalibrateInterval(benchmark::State& state) {
  const auto& run = Run(1'000'000);
  std::vector<double> pred;
  pred.reserve(run.size());
  for (const Sample& s : run)
    pred.push_back(s.true_z_mm + 0.01 * (s.measured.z_mm - s.true_z_mm));
  const FoldAssignment split = AssignFolds(run, 200, 20000, 10);
  std::optional<ScaleKind> forced;
  if (state.range(0) == 0) forced = ScaleKind::kConstant;
  for (auto _ : state) {
    IntervalCalibration cal =
        Calibrate({run, pred, pred, split, Target::kZ}, 0.95, LightRanges(), forced);
    benchmark::DoNotOptimize(cal);
  }
  state.SetItemsProcessed(state.iterations() * run.size());
}
BENCHMARK(BM_CalibrateInterval)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The textbook fit: accumulate X'X and X'y over [1, x, y, z, lux] and solve with a
// Cholesky factorization. No standardization, no rank check, no ranges, no validation.
void BM_NaiveNormalEquations(benchmark::State& state) {
  const auto& run = Run(static_cast<size_t>(state.range(0)));
  for (auto _ : state) {
    Eigen::Matrix<double, 5, 5> xtx = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> xty = Eigen::Matrix<double, 5, 1>::Zero();
    for (const Sample& s : run) {
      Eigen::Matrix<double, 5, 1> row(1.0, s.measured.x_mm, s.measured.y_mm,
                                      s.measured.z_mm, s.measured.lux);
      xtx.selfadjointView<Eigen::Lower>().rankUpdate(row);
      xty += row * s.true_z_mm;
    }
    Eigen::Matrix<double, 5, 1> beta =
        xtx.selfadjointView<Eigen::Lower>().llt().solve(xty);
    benchmark::DoNotOptimize(beta);
  }
  state.SetItemsProcessed(state.iterations() * run.size());
}
BENCHMARK(BM_NaiveNormalEquations)
    ->Arg(1'000)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);

std::string TempDb(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("luxpose-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto path = dir / name;
  for (const char* suffix : {"", "-wal", "-shm"})
    std::filesystem::remove(path.string() + suffix);
  return path.string();
}

std::unique_ptr<storage::Store> StoreWithCamera(const std::string& name) {
  auto store = storage::Store::Open(TempDb(name));
  if (!store.ok()) return nullptr;
  Camera c;
  c.id = "bench";
  if (!(*store)->cameras().Create(c).ok()) return nullptr;
  return std::move(store).value();
}

// One transaction per run, as UploadRun stores it, into a file on disk.
void BM_StoreInsertRun(benchmark::State& state) {
  const auto& run = Run(static_cast<size_t>(state.range(0)));
  auto store = StoreWithCamera("insert.db");
  if (!store) return state.SkipWithError("cannot open the store");
  for (auto _ : state) {
    auto r = store->runs().Insert("bench", {"bench", "", ""}, run);
    if (!r.ok()) return state.SkipWithError(r.status().message().c_str());
    state.PauseTiming();
    (void)store->runs().Delete("bench", r->id);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * run.size());
}
BENCHMARK(BM_StoreInsertRun)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_LoadTrainingSet(benchmark::State& state) {
  const auto& run = Run(static_cast<size_t>(state.range(0)));
  auto store = StoreWithCamera("load.db");
  if (!store) return state.SkipWithError("cannot open the store");
  if (!store->runs().Insert("bench", {"bench", "", ""}, run).ok())
    return state.SkipWithError("cannot store the run");
  for (auto _ : state) {
    auto set = store->runs().LoadTrainingSet("bench", {});
    if (!set.ok() || set->samples.size() != run.size())
      return state.SkipWithError("wrong training set");
    benchmark::DoNotOptimize(set);
  }
  state.SetItemsProcessed(state.iterations() * run.size());
}
BENCHMARK(BM_LoadTrainingSet)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace luxpose

BENCHMARK_MAIN();
