// Brain::step allocates nothing: every heap allocation in this process is counted by a
// replaced global operator new, and the count must not change across steps of every
// preset and CPG. A separate binary, since it replaces operator new for the process.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "core/brain.h"
#include "core/synthetic_body.h"

// The replaced operators pair malloc with free themselves; GCC cannot see that.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  ++allocations;
  const auto a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace flocke {
namespace {

class StepAllocation : public ::testing::TestWithParam<std::tuple<const char*, CpgKind>> {};

TEST_P(StepAllocation, BrainStepAllocatesNothing) {
  BrainConfig config;
  config.preset = std::get<0>(GetParam());
  config.cpg = std::get<1>(GetParam());
  Brain brain(config);
  SyntheticBody body(1);
  MotorCommand command;
  // Sensors that exercise every path: light, ball, obstacle, tilt.
  for (int i = 0; i < 2000; ++i) {
    Sensors s = body.sensors();
    s.ball_visible = (i / 200) % 2 == 0;
    s.ball_distance_m = 0.3f + 0.002f * static_cast<float>(i % 1000);
    s.ball_heading = 0.3f;
    s.light_brightness = (i / 300) % 2 == 0 ? 0.6f : 0.0f;
    s.range_m = (i / 100) % 3 == 0 ? 0.04f + 0.001f * static_cast<float>(i % 100) : kRangeMaxM;
    s.roll_rad = (i / 500) % 2 == 0 ? 0.0f : 1.2f;
    s.upright = upright_from_tilt(s.pitch_rad, s.roll_rad);
    s.fallen = s.upright < 0.3f;
    const long before = allocations.load();
    brain.step(s, command);
    ASSERT_EQ(allocations.load(), before) << "step " << i << " allocated";
    body.apply(command);
  }
}

INSTANTIATE_TEST_SUITE_P(PresetsAndCpgs, StepAllocation,
                         ::testing::Values(std::tuple{"freenove-232", CpgKind::kSine},
                                           std::tuple{"freenove-560", CpgKind::kSine},
                                           std::tuple{"freenove-560", CpgKind::kFreenove},
                                           std::tuple{"freenove-560", CpgKind::kMogli},
                                           std::tuple{"go2", CpgKind::kSine}));

}  // namespace
}  // namespace flocke
