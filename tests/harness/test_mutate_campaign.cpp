// The mutation campaign (harness/mutate/campaign.h) called directly, not through the tool: a few
// mutants of D_GGX, their outcomes, the tally and the two renderings; and the judge that stops
// a run at its first failing block (harness/mutate/judging.h).
//
// run_campaign forks its worker, which makes the Vulkan device: the parent must not hold one.
// ctest runs each test in a process of its own (gtest_discover_tests), so none does here.
#include <gtest/gtest.h>

#include <set>

#include "harness/mutate/campaign.h"
#include "harness/mutate/judging.h"

namespace sc::testing {
namespace {

CampaignOptions ggx(size_t max, size_t max_samples = 0) {
  CampaignOptions o;
  o.library_root = SHADERCONF_SOURCE_DIR "/glsl";
  o.filter = "D_GGX";
  o.seed = 3;
  o.max = max;
  o.max_samples = max_samples;
  o.checkout = SHADERCONF_SOURCE_DIR;
  return o;
}

// A judge of which every sample from 100 on is outside its set.
void fails_from_100(const float*, const float*, uint64_t first, size_t n, Judgement& into) {
  for (uint64_t i = first; i < first + n; ++i) {
    ++into.values;
    if (i >= 100) ++into.failed;
  }
}

TEST(MutantJudge, AJudgeStopsAtTheFirstBlockWithAValueOutsideItsSet) {
  const JudgeFn judge = stop_at_first_failure(fails_from_100);
  Judgement j;
  EXPECT_NO_THROW(judge(nullptr, nullptr, 0, 100, j));  // samples 0-99 pass: the run goes on
  EXPECT_EQ(j.values, 100u);
  EXPECT_THROW(judge(nullptr, nullptr, 100, 50, j), StoppedAtFailure);
  EXPECT_EQ(j.failed, 50u);  // the block itself was judged whole before the stop
}

TEST(MutationCampaign, EveryChosenMutantOfD_GGXIsKilledByItsOwnTest) {
  std::string selected_library;
  size_t observers = 0, survivors = 0;
  CampaignEvents events;
  events.selected = [&](const CampaignResult& r, size_t n) {
    selected_library = r.library.string();
    observers = n;
  };
  events.survived = [&](const Mutant&, const Outcome&) { ++survivors; };
  const CampaignResult r = run_campaign(ggx(4), events);
  EXPECT_EQ(observers, 1u);
  EXPECT_EQ(selected_library, r.library.string());
  EXPECT_EQ(r.candidates, 13u);
  ASSERT_EQ(r.chosen.size(), 4u);
  ASSERT_EQ(r.outcomes.size(), 4u);
  EXPECT_EQ(survivors, 0u);
  std::set<std::string> keys;
  for (size_t i = 0; i < r.chosen.size(); ++i) {
    EXPECT_EQ(r.chosen[i].function, "D_GGX");
    EXPECT_EQ(r.outcomes[i].outcome, "killed") << r.chosen[i].describe() << ": " << r.outcomes[i].detail;
    EXPECT_EQ(r.outcomes[i].by, "D_GGX");
    // Killed by a value outside its set, the run stopped at that block rather than going on.
    EXPECT_NE(r.outcomes[i].detail.find("the run stopped there"), std::string::npos) << r.outcomes[i].detail;
    keys.insert(r.chosen[i].key);
  }
  EXPECT_EQ(keys.size(), 4u);
  EXPECT_TRUE(r.not_judging.empty());
  EXPECT_EQ(r.crashes, 0u);
  const Tally t = r.total();
  EXPECT_EQ(t.killed, 4u);
  ASSERT_TRUE(t.score());
  EXPECT_EQ(*t.score(), 1.0);

  const auto doc = campaign_document(r, ggx(4), "");
  EXPECT_EQ(doc["summary"]["killed"], 4u);
  EXPECT_EQ(doc["mutants"].size(), 4u);
  EXPECT_EQ(doc["selection"]["shard"], "1/1");
  EXPECT_EQ(doc["selection"]["reference"], "port");
  EXPECT_EQ(doc["driver"]["driver_name"].get<std::string>().empty(), false);
  const std::string xml = campaign_junit(r);
  EXPECT_NE(xml.find("tests=\"4\""), std::string::npos) << xml;
  EXPECT_EQ(xml.find("<failure"), std::string::npos) << xml;
}

// One sample (NdotH 0, roughness 0, where D_GGX is 0 whatever its roughness terms do) cannot
// tell most of its mutants from it: they survive, each reported as it is known.
TEST(MutationCampaign, AJudgeOfOneSampleLetsMutantsSurviveAndSaysSo) {
  size_t survivors = 0;
  CampaignEvents events;
  events.survived = [&](const Mutant& m, const Outcome& out) {
    ++survivors;
    EXPECT_EQ(m.function, "D_GGX");
    EXPECT_EQ(out.detail, "observed by D_GGX");
  };
  const CampaignResult r = run_campaign(ggx(5, 1), events);
  const Tally t = r.total();
  EXPECT_EQ(t.mutants, 5u);
  EXPECT_EQ(t.survived, survivors);
  EXPECT_GT(t.survived, 0u);
  ASSERT_TRUE(t.score());
  EXPECT_LT(*t.score(), 1.0);
  EXPECT_NE(campaign_junit(r).find("<failure"), std::string::npos);
}

TEST(MutationCampaign, AShardTakesEveryNthCandidate) {
  CampaignOptions o = ggx(0, 1);
  o.shard_k = 1;
  o.shard_n = 5;
  const CampaignResult r = run_campaign(o);
  EXPECT_EQ(r.candidates, 13u);
  EXPECT_EQ(r.chosen.size(), 3u);  // candidates 1, 6 and 11
  EXPECT_EQ(parse_shard("2/5"), (std::pair<size_t, size_t>{1, 5}));
  EXPECT_FALSE(parse_shard("0/5"));
  EXPECT_FALSE(parse_shard("-1/5"));
  EXPECT_FALSE(parse_shard("6/5"));
}

}  // namespace
}  // namespace sc::testing
