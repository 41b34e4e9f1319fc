// The campaign job's socket reply (job_results.cpp): what `shakectl campaign` prints from.
#include <gtest/gtest.h>

#include "daemon/core/job_results.hpp"

namespace shake::daemon::campaign_reply_test {
namespace {

TEST(CampaignReply, LevelsCarryTheirTableRunsAndLastError) {
  CampaignDone done;
  done.out = "/tmp/c";
  done.iterations = 3;
  done.worst_rmse_rel = 0.031;
  done.levels = {{.level = 0.25, .table_runs = 3, .worst_rmse_rel = 0.06},
                 {.level = 1.0, .table_runs = 3, .worst_rmse_rel = 0.031}};
  const nlohmann::json j = reply_body(JobResult{done});
  ASSERT_TRUE(j.contains("levels")) << j.dump();
  ASSERT_EQ(j["levels"].size(), 2u);
  EXPECT_EQ(j["levels"][0]["level"].get<double>(), 0.25);
  EXPECT_EQ(j["levels"][0]["table_runs"].get<int>(), 3);
  EXPECT_EQ(j["levels"][0]["worst_rmse_rel"].get<double>(), 0.06);
  EXPECT_EQ(j["levels"][1]["table_runs"].get<int>(), 3);
}

TEST(CampaignReply, ACampaignWithoutLevelsHasNoLevelsKey) {
  CampaignDone done;
  done.out = "/tmp/c";
  EXPECT_FALSE(reply_body(JobResult{done}).contains("levels"));
}

}  // namespace
}  // namespace shake::daemon::campaign_reply_test
