// The simulator's 1 kHz path (SimBackend read + write, i.e. one ODE step with
// contacts and sensors) allocates nothing once warmed up. ODE allocates with
// malloc, so this counts malloc/calloc/realloc (glibc), not just operator new.
// Under AddressSanitizer the sanitizer owns malloc, so the test is skipped.

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

#include "sim/arm_plant.hpp"
#include "sim/sim_backend.hpp"
#include "support/standing_world.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define LOCOMAN_COUNT_MALLOC 0
#else
#define LOCOMAN_COUNT_MALLOC 1
namespace {
std::atomic<long> g_mallocs{0};
}
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  ++g_mallocs;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  ++g_mallocs;
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  ++g_mallocs;
  return __libc_realloc(p, n);
}
#endif

namespace locoman::sim {
namespace {

TEST(SimAlloc, NoHeapAllocationAcross1000Ticks) {
#if !LOCOMAN_COUNT_MALLOC
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  const RobotConfig robot = loadRobotConfig("config/robot/aliengo.yaml");
  for (const char* file : {"config/world/default.yaml", "config/world/box_8kg.yaml", "config/world/door.yaml"}) {
    for (Stepper stepper : {Stepper::kWorldStep, Stepper::kQuickStep}) {
      SCOPED_TRACE(file);
      WorldConfig wc = loadWorldConfig(file);
      wc.solver.stepper = stepper;
      test::StandingWorld rig(robot, wc);
      World& world = rig.world;
      SimBackend& backend = rig.backend;
      CycleInput& in = rig.in;
      CycleOutput& out = rig.out;
      std::uint64_t tick = 0;
      for (; tick < 200; ++tick) {  // warm-up: ODE sizes its step arena
        backend.read(tick, in);
        backend.write(out);
      }
      const long before = g_mallocs.load();
      for (; tick < 1200; ++tick) {
        backend.read(tick, in);
        world.applyExternalForce(Vec3(5.0, 0.0, 0.0), 1);
        backend.write(out);
      }
      EXPECT_EQ(g_mallocs.load() - before, 0);
      EXPECT_GT(world.lastContactCount(), 0);
      // The counter is live: a snapshot (a vector of body records) does allocate.
      const long at = g_mallocs.load();
      const Snapshot snap = world.snapshot();
      EXPECT_GT(g_mallocs.load(), at);
      EXPECT_FALSE(snap.bodies.empty());
    }
  }
#endif
}

}  // namespace
}  // namespace locoman::sim
