// Drift profiles: the reference's JSON, and errors naming the file.
#include "models/drift_profile.h"

#include <gtest/gtest.h>

#include <fstream>

namespace flocke {
namespace {

std::filesystem::path write(const char* name, const char* text) {
  const auto path = std::filesystem::path(FLOCKE_TEST_TMP) / name;
  std::ofstream(path) << text;
  return path;
}

TEST(DriftProfile, ReadsTheMeasuredUnit) {
  const auto path =
      write("unit.json", R"({"yaw_drift": {"rate_deg_per_s": -1.5, "noise_std_deg_per_s": 0.5,
      "accelerates_under_load": true, "max_rate_deg_per_s": 2.0},
      "roll_bias": {"mean_deg": -1.8, "noise_std_deg": 0.3}, "servo_asymmetry": {"FL": 1.0}})");
  const DriftProfile p = load_drift_profile(path);
  EXPECT_TRUE(p.enabled);
  EXPECT_FLOAT_EQ(p.yaw_rate_deg_per_s, -1.5f);
  EXPECT_FLOAT_EQ(p.yaw_max_rate_deg_per_s, 2.0f);
  EXPECT_TRUE(p.yaw_accelerates_under_load);
  EXPECT_FLOAT_EQ(p.roll_mean_deg, -1.8f);
}

TEST(DriftProfile, BadFilesAreErrorsNamingTheFileAndTheProblem) {
  EXPECT_THROW(load_drift_profile("/no/such/drift.json"), Error);
  const auto garbage = write("garbage.json", "{not json");
  try {
    load_drift_profile(garbage);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.json"), std::string::npos);
  }
  const auto wrong = write("wrong.json", R"({"yaw_drift": {"rate_deg_per_s": "fast"}})");
  try {
    load_drift_profile(wrong);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rate_deg_per_s"), std::string::npos);
  }
}

}  // namespace
}  // namespace flocke
