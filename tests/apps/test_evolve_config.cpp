// tipgrasp evolve --config: R*'s training and table settings under the keys the output's params print.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "tipgrasp/apps/evolve_commands.hpp"
#include "tipgrasp/core/error.hpp"

using namespace tipgrasp;

namespace {

// --config FILE reads R*'s training and table settings under the keys the output's params print
// (rstarTrainingJson): the defaults round-trip, a subset sets only what it names, and bad keys, groups and
// types are refused with the key named.
TEST(Evolve, ConfigSetsTheRStarSettingsUnderTheKeysTheParamsPrint) {
  const apps::EvolveOptions defaults;
  apps::EvolveOptions o;
  apps::applyEvolveConfig(apps::rstarTrainingJson(defaults), o);
  EXPECT_EQ(apps::rstarTrainingJson(o), apps::rstarTrainingJson(defaults));
  apps::applyEvolveConfig(Json::parse(R"({"rstar": {"table_grasps": 7, "strongest_share": 0.75, "train": true,
                                                    "coverage_holdout": 0}})"),
                          o);
  EXPECT_EQ(o.table_grasps, 7);
  EXPECT_EQ(o.rstar_strongest_share, 0.75);
  EXPECT_TRUE(o.train_rstar);
  EXPECT_EQ(o.forest.coverage_holdout, 0.0);
  EXPECT_EQ(o.rstar_candidates, defaults.rstar_candidates);
  EXPECT_EQ(o.rstar_adapt_experiences, defaults.rstar_adapt_experiences);
  Json changed = apps::rstarTrainingJson(defaults);
  changed["rstar"]["table_grasps"] = 7;
  changed["rstar"]["strongest_share"] = 0.75;
  changed["rstar"]["train"] = true;
  changed["rstar"]["coverage_holdout"] = 0.0;
  EXPECT_EQ(apps::rstarTrainingJson(o), changed);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {R"({"rstar": {"table_grasp": 7}})", "rstar.table_grasp"},
      {R"({"rstar": {"table_grasps": "ten"}})", "rstar.table_grasps"},
      {R"({"rstar": {"table_grasps": 7.5}})", "rstar.table_grasps"},
      {R"({"rstar": {"min_experiences": -1}})", "rstar.min_experiences"},
      {R"({"rstar": {"train": 1}})", "rstar.train"},
      {R"({"dreaming": {"beta": 1}})", "dreaming"},
      {R"({"rstar": 3})", "rstar"},
      {R"([1, 2])", "--config"},
  };
  for (const auto& [text, key] : bad) {
    apps::EvolveOptions before;
    try {
      apps::applyEvolveConfig(Json::parse(text), before);
      ADD_FAILURE() << text << " was accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

}  // namespace
