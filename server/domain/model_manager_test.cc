// ModelManager: pinned versions, aliases only on loaded versions, lock-free snapshots.
#include "server/domain/model_manager.h"

#include <gtest/gtest.h>

#include <memory>

namespace luxpose::server {
namespace {

ModelHandle Version(const std::string& camera_id, int64_t version) {
  auto m = std::make_shared<ModelVersion>();
  m->camera_id = camera_id;
  m->version = version;
  return m;
}

TEST(ModelManagerTest, APinnedHandleSurvivesUnload) {
  ModelManager models;
  models.Load(Version("cam", 1));
  ModelHandle pinned = models.Loaded("cam", 1);
  ASSERT_NE(pinned, nullptr);
  models.Unload("cam", 1);
  EXPECT_EQ(models.Loaded("cam", 1), nullptr);
  EXPECT_EQ(pinned->version, 1);  // the request holding it still reads it
  EXPECT_EQ(pinned.use_count(), 1);
}

TEST(ModelManagerTest, AnAliasCannotPointAtAnUnloadedVersion) {
  ModelManager models;
  Status s = models.SetAlias("cam", "production", 2);
  EXPECT_EQ(s.code(), Code::kFailedPrecondition) << s.ToString();
  EXPECT_EQ(models.Aliased("cam", "production"), nullptr);
  EXPECT_TRUE(models.Aliases("cam").empty());
  models.Load(Version("cam", 2));
  ASSERT_TRUE(models.SetAlias("cam", "production", 2).ok());
  ASSERT_NE(models.Aliased("cam", "production"), nullptr);
  EXPECT_EQ(models.Aliased("cam", "production")->version, 2);
}

TEST(ModelManagerTest, AnAliasedVersionStaysLoaded) {
  ModelManager models;
  models.Load(Version("cam", 1));
  ASSERT_TRUE(models.SetAlias("cam", "staging", 1).ok());
  models.Unload("cam", 1);
  EXPECT_NE(models.Loaded("cam", 1), nullptr);
  EXPECT_EQ(models.Aliases("cam").at("staging"), 1);
}

TEST(ModelManagerTest, ForgetDropsEveryVersionAndAliasOfOneCamera) {
  ModelManager models;
  models.Load(Version("a", 1));
  models.Load(Version("b", 1));
  ASSERT_TRUE(models.SetAlias("a", "production", 1).ok());
  ASSERT_TRUE(models.SetAlias("b", "production", 1).ok());
  models.Forget("a");
  EXPECT_EQ(models.Loaded("a", 1), nullptr);
  EXPECT_TRUE(models.Aliases("a").empty());
  EXPECT_NE(models.Aliased("b", "production"), nullptr);
}

}  // namespace
}  // namespace luxpose::server
