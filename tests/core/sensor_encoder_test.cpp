// The 48-channel layout of decision 5 and the vision boost of decision 9.
#include "core/sensor_encoder.h"

#include <gtest/gtest.h>

#include <cmath>

namespace flocke {
namespace {

TEST(SensorEncoder, StandingRobotEncodesMidRangeJointsAndFullUpright) {
  Sensors s;
  InputChannels c;
  encode_sensors(s, 0.0f, c);
  for (int j = 0; j < 12; ++j) EXPECT_FLOAT_EQ(c[j], 0.5f);
  EXPECT_FLOAT_EQ(c[kCpgPhaseSin], 0.0f);
  EXPECT_FLOAT_EQ(c[kCpgPhaseCos], 1.0f);
  EXPECT_FLOAT_EQ(c[kPitchChannel], 0.5f);
  EXPECT_FLOAT_EQ(c[kUprightChannel], 1.0f);
  EXPECT_FLOAT_EQ(c[kUltrasonicChannel], 0.0f);  // nothing in range
  for (int ch = kFirstPaddingChannel; ch < kInputChannelCount; ++ch) EXPECT_EQ(c[ch], 0.0f);
}

TEST(SensorEncoder, UltrasonicIsSqrtOfOneMinusDistanceOverFourMetres) {
  Sensors s;
  InputChannels c;
  s.range_m = 1.0f;
  encode_sensors(s, 0.0f, c);
  EXPECT_NEAR(c[kUltrasonicChannel], std::sqrt(0.75f), 1e-6f);
  s.range_m = 0.05f;
  encode_sensors(s, 0.0f, c);
  EXPECT_GT(c[kUltrasonicChannel], 0.99f);
}

TEST(SensorEncoder, LeftAndRightTargetsUseSeparateChannels) {
  Sensors s;
  InputChannels c;
  s.light_brightness = 1.0f;
  s.light_heading = 0.4f;  // left
  s.ball_visible = true;
  s.ball_distance_m = 3.0f;
  s.ball_heading = -0.2f;  // right
  encode_sensors(s, 0.0f, c);
  EXPECT_FLOAT_EQ(c[kLightLeftChannel], 0.4f);
  EXPECT_FLOAT_EQ(c[kLightRightChannel], 0.0f);
  EXPECT_FLOAT_EQ(c[kBallLeftChannel], 0.0f);
  EXPECT_FLOAT_EQ(c[kBallRightChannel], 0.2f);
  EXPECT_FLOAT_EQ(c[kBallSalienceChannel], 0.8f);
}

TEST(SensorEncoder, VisionBoostAmplifiesOnlyEnvironmentChannels) {
  Sensors s;
  s.range_m = 1.0f;
  s.light_brightness = 0.5f;
  s.joint_angle_rad[0] = 0.3f;
  InputChannels plain, boosted;
  encode_sensors(s, 1.0f, plain);
  boosted = plain;
  apply_vision_boost(0.5f, SensorEncoderConfig{}, boosted);
  for (int ch = 0; ch < kInputChannelCount; ++ch) {
    const bool environment = ch >= kFirstEnvironmentChannel && ch < kEnvironmentChannelEnd;
    if (environment && plain[ch] != 0.0f) {
      EXPECT_FLOAT_EQ(boosted[ch], plain[ch] * 1.5f) << ch;
    } else {
      EXPECT_FLOAT_EQ(boosted[ch], plain[ch]) << ch;  // joints, phase, IMU, padding untouched
    }
  }
  InputChannels low = plain;
  apply_vision_boost(0.04f, SensorEncoderConfig{}, low);  // below threshold: nothing
  EXPECT_EQ(low, plain);
}

}  // namespace
}  // namespace flocke
