// The PCA9685 driver against a register-level model of the chip.
#include "client/hardware/pca9685.h"

#include <gtest/gtest.h>

#include "client/hardware/freenove_servos.h"
#include "device_models.h"

namespace flocke::hardware {
namespace {

using testing::FakeI2cBus;
using testing::Pca9685Model;

void no_sleep(std::chrono::microseconds) {}

// A driver on a bus with the chip model at 0x40, set up, with the set-up's writes cleared.
struct SetUpRig {
  FakeI2cBus bus;
  Pca9685Model chip;
  Pca9685 driver{bus, {}, no_sleep};
  SetUpRig() {
    bus.attach(0x40, chip);
    driver.set_up();
    bus.writes.clear();
  }
};

TEST(Pca9685, SetUpWritesSleepPrescaleWakeAndRestartInThatOrder) {
  FakeI2cBus bus;
  Pca9685Model chip;
  bus.attach(0x40, chip);
  Pca9685 driver(bus, {}, no_sleep);
  driver.set_up();
  const std::vector<std::vector<std::uint8_t>> expected{{0x00, 0x00}, {0x01, 0x04}, {0x00, 0x10},
                                                        {0xFE, 121},  {0x00, 0x20}, {0x00, 0xA0}};
  ASSERT_EQ(bus.writes.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(bus.writes[i].address, 0x40);
    EXPECT_EQ(bus.writes[i].bytes, expected[i]) << "write " << i;
  }
  // What the chip made of it: 50 Hz (the prescale landed while asleep), awake, restarted.
  EXPECT_EQ(chip.prescale(), 121);
  EXPECT_NEAR(chip.pwm_hz(), 50.0, 0.1);
  EXPECT_FALSE(chip.asleep());
  EXPECT_TRUE(chip.restarted);
}

TEST(Pca9685, PrescaleFollowsTheDatasheetFormula) {
  EXPECT_EQ(Pca9685::prescale_for(50.0f, 25.0e6f), 121);
  EXPECT_EQ(Pca9685::prescale_for(200.0f, 25.0e6f), 30);  // the chip's reset value
  EXPECT_EQ(Pca9685::prescale_for(1526.0f, 25.0e6f), 3);
}

TEST(Pca9685, AServoAngleBecomesItsPulseWidth) {
  SetUpRig rig;
  auto& [bus, chip, driver] = rig;
  driver.set_off_ticks(4, servo_pulse_ticks(90.0f));
  // One transfer: LED4_ON_L, on = 0, off = 307 = 0x133.
  ASSERT_EQ(bus.writes.size(), 1u);
  EXPECT_EQ(bus.writes[0].bytes, (std::vector<std::uint8_t>{0x16, 0x00, 0x00, 0x33, 0x01}));
  // The 0.5-2.5 ms servo range, within one tick (4.9 us) of the ideal pulse.
  const double tick_us = 122.0 / 25.0;
  EXPECT_NEAR(chip.pulse_us(4), 1500.0, tick_us);
  driver.set_off_ticks(4, servo_pulse_ticks(18.0f));
  EXPECT_NEAR(chip.pulse_us(4), 500.0 + 18.0 / 180.0 * 2000.0, tick_us);
  // The kit's limits clamp: 0 and 180 degrees give the 18 and 162 degree pulses.
  driver.set_off_ticks(4, servo_pulse_ticks(0.0f));
  EXPECT_NEAR(chip.pulse_us(4), 700.0, tick_us);
  driver.set_off_ticks(4, servo_pulse_ticks(180.0f));
  EXPECT_NEAR(chip.pulse_us(4), 2300.0, tick_us);
  driver.set_off_ticks(4, servo_pulse_ticks(std::nanf("")));
  EXPECT_NEAR(chip.pulse_us(4), 1500.0, tick_us);
}

TEST(Pca9685, ABurstWritesConsecutiveChannelsInOneTransfer) {
  SetUpRig rig;
  auto& [bus, chip, driver] = rig;
  std::array<std::uint16_t, 12> ticks{};
  for (int i = 0; i < 12; ++i) ticks[i] = static_cast<std::uint16_t>(200 + 10 * i);
  driver.set_off_ticks(2, ticks);
  ASSERT_EQ(bus.writes.size(), 1u);
  EXPECT_EQ(bus.writes[0].bytes.size(), 49u);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(chip.off_ticks(2 + i), 200 + 10 * i) << "channel " << i;
  EXPECT_EQ(chip.off_ticks(14), 0);                     // untouched
  EXPECT_THROW(driver.set_off_ticks(5, ticks), Error);  // 5..16 is past channel 15
}

TEST(Pca9685, WithoutTheSetUpTheChipIgnoresAutoIncrementedWrites) {
  // The model's check of the driver's contract: a burst before set_up lands in one register.
  FakeI2cBus bus;
  Pca9685Model chip;
  bus.attach(0x40, chip);
  Pca9685 driver(bus, {}, no_sleep);
  driver.set_off_ticks(4, 307);
  EXPECT_NE(chip.off_ticks(4), 307);
}

}  // namespace
}  // namespace flocke::hardware
