// summary.json read back by --resume (daemon/jobs/campaign_summary.hpp): a value of the wrong
// kind or out of its type's range is refused naming the key (issue 24; before: `"reason": 5`
// escaped as nlohmann's type_error, and `"resumed": 1e300` was cast to int, undefined
// behaviour, both found by fuzz_campaign_folder's summaries).
#include <gtest/gtest.h>

#include <string>

#include "config/diagnostic.hpp"
#include "daemon/jobs/campaign_summary.hpp"

namespace shake::daemon::campaign_summary_read_test {
namespace {

using nlohmann::json;

json a_summary() {
  CampaignSummary s;
  s.channels = {"X1", "Y1"};
  s.fs_hz = 1000.0;
  s.requested_iterations = 3;
  s.metrics_band_hz = {0.1, 20.0};
  IterationEntry e;
  e.k = 0;
  e.table_runs = 1;
  e.rmse_abs_g = {0.01, 0.02};
  e.rmse_rel = {0.1, 0.2};
  s.iterations.push_back(e);
  return to_json(s);
}

std::string refusal(const json& j) {
  try {
    (void)summary_from_json(j, "/c/summary.json");
  } catch (const config::InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(CampaignSummaryRead, AWrittenSummaryReadsBackAsWritten) {
  const json j = a_summary();
  EXPECT_EQ(to_json(summary_from_json(j, "/c/summary.json")), j);
}

TEST(CampaignSummaryRead, AValueOfTheWrongKindOrRangeIsRefusedNamingItsKey) {
  struct Case {
    const char* key;
    json value;
    const char* says;
  };
  const Case cases[] = {
      {"reason", 5, "summary.json: reason"},
      {"resumed", 1e300, "resumed: 1e+300 is not an integer in range"},
      {"resumed", 2.5, "resumed: 2.5 is not an integer in range"},
      {"requested_iterations", 4294967297LL, "requested_iterations: 4294967297 is not an integer"},
      {"interrupted_runs", json::array({5}), "summary.json"},
      {"levels", json::array({json::object({{"level", 1.0}, {"table_runs", 1e300}})}),
       "levels[0].table_runs"},
  };
  for (const Case& c : cases) {
    json j = a_summary();
    j[c.key] = c.value;
    EXPECT_NE(refusal(j).find(c.says), std::string::npos) << c.key << ": " << refusal(j);
  }
  json k = a_summary();
  k["iterations"][0]["k"] = 1e300;
  EXPECT_NE(refusal(k).find("iterations[0].k: 1e+300 is not an integer in range"),
            std::string::npos)
      << refusal(k);
}

}  // namespace
}  // namespace shake::daemon::campaign_summary_read_test
