# Pure model math: Eigen only, no I/O.
add_library(luxpose_model camera.cc sample.cc light_ranges.cc features.cc regression.cc
  range_search.cc model_version.cc folds.cc candidates.cc shrinkage.cc interval_scale.cc interval.cc trainer.cc
  verification.cc paired_comparison.cc extrinsics.cc
  retrain.cc version_checks.cc identifiability.cc edge_checks.cc calibration_plan.cc correction.cc refusal.cc one_euro.cc scale_check.cc activation_rule.cc)
target_link_libraries(luxpose_model PUBLIC luxpose_common Eigen3::Eigen)
