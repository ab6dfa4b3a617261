// VersionManager on a real SQLite store: versions stored, loaded and published; aliases
// moved and rolled back in memory as in the store; deletion guarded by aliases.
#include "server/domain/version_manager.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <vector>

#include "model/trainer.h"
#include "server/domain/test_support.h"

namespace luxpose::server {
namespace {

class VersionManagerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store = storage::Store::Open(dir_.File("luxpose.db"));
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    store_ = std::move(store).value();
    Camera camera;
    camera.id = "cam-1";
    ASSERT_TRUE(store_->cameras().Create(camera).ok());
    versions_ = std::make_unique<VersionManager>(
        *store_, observer_, [this](auto& c) { forgotten_.push_back(c); });
    TrainOptions options;
    options.method = Method::kSimple;
    auto trained = TrainModel(BundledRun(), options);
    ASSERT_TRUE(trained.ok()) << trained.status().ToString();
    model_ = std::move(trained).value();
    model_.camera_id = "cam-1";
  }

  // Every event published so far, in order.
  std::vector<ModelEvent> Drain(ModelEvents::Subscription& sub) {
    std::vector<ModelEvent> out;
    ModelEvent e;
    while (sub.Next(&e, std::chrono::milliseconds(0))) out.push_back(e);
    return out;
  }

  TempDir dir_;
  std::unique_ptr<storage::Store> store_;
  EngineObserver observer_;
  std::vector<std::string> forgotten_;
  std::unique_ptr<VersionManager> versions_;
  ModelVersion model_;
};

TEST_F(VersionManagerTest, TheFirstVersionServesAndIsAnnounced) {
  auto sub = versions_->events().Subscribe();
  auto v1 = versions_->Add(model_, false);
  ASSERT_TRUE(v1.ok()) << v1.status().ToString();
  EXPECT_EQ((*v1)->version, 1);
  EXPECT_EQ(versions_->Aliases("cam-1").at("production"), 1);
  auto events = Drain(*sub);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, ModelEvent::kVersionCreated);
  EXPECT_EQ(events[1].kind, ModelEvent::kAliasMoved);
  EXPECT_EQ(events[1].alias, "production");
}

TEST_F(VersionManagerTest, ActivateAndRollbackMoveMemoryAndStoreAlike) {
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  EXPECT_EQ(versions_->Aliases("cam-1").at("production"), 1);
  auto moved = versions_->Activate("cam-1", 2, "");
  ASSERT_TRUE(moved.ok()) << moved.status().ToString();
  EXPECT_EQ(moved->previous_version, 1);
  EXPECT_EQ(versions_->Aliased("cam-1", "production")->version, 2);
  auto back = versions_->Rollback("cam-1", "");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->version, 1);
  EXPECT_EQ(versions_->Aliased("cam-1", "production")->version, 1);
  auto stored = store_->versions().ListAliases("cam-1");
  ASSERT_TRUE(stored.ok());
  ASSERT_EQ(stored->size(), 1u);
  EXPECT_EQ(stored->front().version, 1);
}

TEST_F(VersionManagerTest, AnAliasedVersionCannotBeDeleted) {
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  EXPECT_EQ(versions_->Delete("cam-1", 1).code(), Code::kFailedPrecondition);
  ASSERT_TRUE(versions_->Delete("cam-1", 2).ok());
  EXPECT_EQ(versions_->Get("cam-1", 2).status().code(), Code::kNotFound);
  EXPECT_TRUE(versions_->Get("cam-1", 1).ok());
}

TEST_F(VersionManagerTest, AnUnknownVersionMovesNoAlias) {
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  EXPECT_EQ(versions_->Activate("cam-1", 7, "staging").status().code(), Code::kNotFound);
  EXPECT_EQ(versions_->Aliases("cam-1").count("staging"), 0u);
  EXPECT_EQ(versions_->Get("cam-1", 0).status().code(), Code::kInvalidArgument);
}

TEST_F(VersionManagerTest, DeletingTheCameraForgetsItsVersions) {
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  auto deleted = versions_->DeleteCamera("cam-1");
  ASSERT_TRUE(deleted.ok()) << deleted.status().ToString();
  EXPECT_EQ(deleted->versions, 1);
  EXPECT_TRUE(versions_->Aliases("cam-1").empty());
  EXPECT_EQ(forgotten_, std::vector<std::string>{"cam-1"});
}

TEST_F(VersionManagerTest, AReopenedManagerServesWhatTheStoreHolds) {
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  ASSERT_TRUE(versions_->Add(model_, false).ok());
  ASSERT_TRUE(versions_->Activate("cam-1", 2, "").ok());
  VersionManager again(*store_, observer_, nullptr);
  ASSERT_TRUE(again.LoadServing().ok());
  ASSERT_NE(again.Aliased("cam-1", "production"), nullptr);
  EXPECT_EQ(again.Aliased("cam-1", "production")->version, 2);
}

}  // namespace
}  // namespace luxpose::server
