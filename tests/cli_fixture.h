// A real server on a loopback port, and luxposectl run against it: the fixture of the
// tests that drive the CLI as an operator would.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace luxpose::testing {

class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<ServerProcess>((dir_.path() / "luxpose.db").string());
    ASSERT_FALSE(server_->address().empty());
  }
  CommandResult Ctl(const std::vector<std::string>& args) {
    return RunCtl(server_->address(), args);
  }
  // The command with --json: exit 0, nothing on stderr, exactly one JSON document.
  nlohmann::json CtlJson(std::vector<std::string> args) {
    args.push_back("--json");
    CommandResult r = Ctl(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  }

  TempDir dir_;
  std::unique_ptr<ServerProcess> server_;
};

}  // namespace luxpose::testing
