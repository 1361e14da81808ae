// The HC-SR04 timing and median filter against a model of the sensor on a virtual clock.
#include "client/hardware/hcsr04.h"

#include <gtest/gtest.h>

#include "device_models.h"

namespace flocke::hardware {
namespace {

using testing::HcSr04Model;

TEST(HcSr04, MeasuresTheRoundTripWithATenMicrosecondTrigger) {
  HcSr04Model model;
  HcSr04 sonar(model);
  model.distance_cm = 50.0;
  EXPECT_NEAR(sonar.measure_once_cm(), 50.0, 0.05);
  model.distance_cm = 2.5;
  EXPECT_NEAR(sonar.measure_once_cm(), 2.5, 0.05);
  ASSERT_FALSE(model.trigger_widths.empty());
  for (auto w : model.trigger_widths) EXPECT_GE(w, std::chrono::microseconds(10));
  EXPECT_EQ(sonar.timeouts(), 0);
}

TEST(HcSr04, AnEchoThatNeverRisesOrNeverFallsIsNothingInRange) {
  HcSr04Model model;
  HcSr04 sonar(model);
  model.connected = false;  // no echo at all: 30 ms timeout
  EXPECT_EQ(sonar.measure_once_cm(), 400.0f);
  model.connected = true;
  model.distance_cm.reset();  // 38 ms echo, past the 30 ms timeout
  EXPECT_EQ(sonar.measure_once_cm(), 400.0f);
  EXPECT_EQ(sonar.timeouts(), 2);
}

TEST(HcSr04, ReadingsBeyondFourHundredCentimetresAreNothingInRangeAndUnderTwoAreTwo) {
  HcSr04Model model;
  HcSr04 sonar(model);
  model.distance_cm = 1.0;  // a nose against the wall is near, not open space
  EXPECT_EQ(sonar.measure_once_cm(), 2.0f);
  model.distance_cm = 450.0;
  EXPECT_EQ(sonar.measure_once_cm(), 400.0f);
  model.distance_cm = 399.0;
  EXPECT_NEAR(sonar.measure_once_cm(), 399.0, 0.1);
}

TEST(HcSr04, TheMedianOfFiveRejectsTwoOutliers) {
  HcSr04Model model;
  HcSr04 sonar(model);
  float median = 0;
  for (double d : {80.0, 5.0, 81.0, 300.0, 79.0}) {
    model.distance_cm = d;
    median = sonar.measure_cm();
  }
  EXPECT_NEAR(median, 80.0, 0.1);
}

TEST(HcSr04, TwoLostEchoesOfFiveStillSeeTheWallAndThreeDoNot) {
  HcSr04Model model;
  HcSr04 sonar(model);
  for (double d : {80.0, 81.0, 79.0, 82.0, 80.0}) {
    model.distance_cm = d;
    sonar.measure_cm();
  }
  model.connected = false;
  sonar.measure_cm();
  sonar.measure_cm();  // the last five: 79, 82, 80, lost, lost
  EXPECT_NEAR(sonar.median_cm(), 82.0, 0.1);
  sonar.measure_cm();
  EXPECT_EQ(sonar.median_cm(), 400.0f);
}

TEST(HcSr04, AFreshSensorReadsNothingInRangeUntilItHasMeasured) {
  HcSr04Model model;
  HcSr04 sonar(model);
  EXPECT_EQ(sonar.median_cm(), 400.0f);
}

}  // namespace
}  // namespace flocke::hardware
