// The hills scene's heightfield: the drawn ground is where MuJoCo's collision puts it (a
// ray cast against the heightfield), has the promised relief and no more, differs by seed,
// is level where runs start, and the body measures its height above it.
#include "models/hills_terrain.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/random.h"
#include "models/mujoco_body.h"
#include "models/world.h"

namespace flocke {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

MujocoBody body_on_hills(const BodyDescription& d, std::uint64_t seed) {
  MujocoBody body(World::load(models_directory() / d.file, models_directory() / "scenes/hills.xml"),
                  d);
  mjModel* m = body.world().model();
  draw_hills(m, m->geom_dataid[find_heightfield_geom(m)], seed);
  return body;
}

TEST(HillsTerrain, GroundHeightIsWhereARayMeetsTheHeightfield) {
  MujocoBody body = body_on_hills(freenove_description(), 3);
  const mjModel* m = body.world().model();
  mjData* d = body.world().data();
  const int floor = find_heightfield_geom(m);
  ASSERT_GE(floor, 0);
  mj_forward(m, d);
  Random random(11);
  double worst_m = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double x = random.uniform(2.0f, 40.0f), y = random.uniform(-15.0f, 15.0f);
    const mjtNum from[3] = {x, y, 2.0}, down[3] = {0.0, 0.0, -1.0};
    int hit = -1;
    const mjtNum distance = mj_ray(m, d, from, down, nullptr, 1, -1, &hit);
    ASSERT_EQ(hit, floor);
    worst_m = std::max(worst_m, std::abs((2.0 - distance) - heightfield_ground_z(m, floor, x, y)));
  }
  EXPECT_LT(worst_m, 0.002);
}

TEST(HillsTerrain, HasReliefWithSlopesNoSteeperThanFifteenDegrees) {
  for (std::uint64_t seed : {1, 2, 3}) {
    MujocoBody body = body_on_hills(freenove_description(), seed);
    const mjModel* m = body.world().model();
    const int floor = find_heightfield_geom(m);
    double low = 1e9, high = -1e9, steepest = 0.0;
    const double step_m = 0.25;
    for (double x = -30.0; x < 30.0; x += step_m) {
      for (double y = -10.0; y < 10.0; y += step_m) {
        const double z = heightfield_ground_z(m, floor, x, y);
        low = std::min(low, z);
        high = std::max(high, z);
        const double dx = heightfield_ground_z(m, floor, x + step_m, y) - z;
        const double dy = heightfield_ground_z(m, floor, x, y + step_m) - z;
        steepest = std::max(steepest, std::atan(std::hypot(dx, dy) / step_m) * kRadToDeg);
      }
    }
    EXPECT_GT(high - low, 0.15) << "seed " << seed;
    EXPECT_GT(steepest, 6.0) << "seed " << seed;
    EXPECT_LT(steepest, 15.0) << "seed " << seed;
  }
}

TEST(HillsTerrain, EachSeedDrawsItsOwnHillsAndTheSameSeedTheSame) {
  const BodyDescription d = freenove_description();
  MujocoBody a = body_on_hills(d, 5), again = body_on_hills(d, 5), other = body_on_hills(d, 6);
  const int floor = find_heightfield_geom(a.world().model());
  for (double x : {3.0, 7.5, 12.0}) {
    const double z = heightfield_ground_z(a.world().model(), floor, x, 2.0);
    EXPECT_EQ(z, heightfield_ground_z(again.world().model(), floor, x, 2.0));
    EXPECT_NE(z, heightfield_ground_z(other.world().model(), floor, x, 2.0));
  }
}

TEST(HillsTerrain, TheStartIsLevel) {
  MujocoBody body = body_on_hills(go2_description(), 4);
  const int floor = find_heightfield_geom(body.world().model());
  for (double angle = 0.0; angle < 6.3; angle += 0.5) {
    EXPECT_NEAR(heightfield_ground_z(body.world().model(), floor, 0.7 * std::cos(angle),
                                     0.7 * std::sin(angle)),
                0.0, 1e-6);
  }
}

TEST(HillsTerrain, ABodyResetOnASlopeStandsAtItsHeightAboveTheGround) {
  for (const BodyDescription& d : {freenove_description(), go2_description()}) {
    MujocoBody body = body_on_hills(d, 2);
    double steepest_z = 0.0, at_x = 0.0, at_y = 0.0;  // a spot where the ground is high or low
    for (double x = 3.0; x < 15.0; x += 0.5) {
      const double z = body.ground_z(static_cast<float>(x), 1.0f);
      if (std::abs(z) > std::abs(steepest_z)) steepest_z = z, at_x = x, at_y = 1.0;
    }
    ASSERT_GT(std::abs(steepest_z), 0.05) << d.name;
    body.reset(static_cast<float>(at_x), static_cast<float>(at_y), 0.3f);
    MotorCommand stand;
    for (int i = 0; i < 400; ++i) {  // 2 s
      body.apply(stand);
      body.step();
    }
    EXPECT_FALSE(body.fallen()) << d.name;
    EXPECT_NEAR(body.height(), d.stand_height_m, 0.3 * d.stand_height_m) << d.name;
    EXPECT_GE(body.feet_in_contact(), 3) << d.name;
  }
}

}  // namespace
}  // namespace flocke
