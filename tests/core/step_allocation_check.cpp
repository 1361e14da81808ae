// Brain::step allocates nothing: every heap allocation in this process is counted by
// interposed malloc and friends, and the count must not change across steps of every
// preset and CPG. A separate binary, since it replaces the allocator for the process.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <Eigen/Core>

#include "core/brain.h"
#include "scripted_sensors.h"

// Every heap allocation of the process goes through malloc, calloc, realloc or the aligned
// variants (operator new and Eigen's allocator call them), so interposing them counts all.
// glibc exports its own implementations as __libc_*.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
std::atomic<long> allocations{0};
}

extern "C" {
void* malloc(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
void free(void* p) { __libc_free(p); }
}

namespace flocke {
namespace {

class StepAllocation : public ::testing::TestWithParam<std::tuple<const char*, CpgKind>> {};

TEST_P(StepAllocation, BrainStepAllocatesNothing) {
  BrainConfig config;
  config.preset = std::get<0>(GetParam());
  config.cpg = std::get<1>(GetParam());
  Brain brain(config);
  testing::ScriptedSensors sensors(1);
  MotorCommand command;
  for (int i = 0; i < 4000; ++i) {
    const Sensors s = sensors.at(i);
    if (i == 2500) brain.reset_episode();  // outside the counted step, as a body reset is
    const long before = allocations.load();
    brain.step(s, command);
    const long after = allocations.load();
    ASSERT_EQ(after, before) << "step " << i << " allocated";
    sensors.apply(command);
  }
}

// The counter itself works: an Eigen temporary and a std::vector are both seen.
TEST(StepAllocation, CounterSeesEigenAndStandardAllocations) {
  const long before = allocations.load();
  Eigen::ArrayXf scratch = Eigen::ArrayXf::Zero(1000);
  std::vector<int> numbers(10);
  EXPECT_GE(allocations.load() - before, 2);
  EXPECT_EQ(scratch.size() + static_cast<long>(numbers.size()), 1010);
}

INSTANTIATE_TEST_SUITE_P(PresetsAndCpgs, StepAllocation,
                         ::testing::Values(std::tuple{"freenove-232", CpgKind::kSine},
                                           std::tuple{"freenove-560", CpgKind::kSine},
                                           std::tuple{"freenove-560", CpgKind::kFreenove},
                                           std::tuple{"freenove-560", CpgKind::kMogli},
                                           std::tuple{"go2", CpgKind::kSine}));

}  // namespace
}  // namespace flocke
