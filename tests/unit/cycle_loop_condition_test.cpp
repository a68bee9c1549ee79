// CycleLoop's end condition (LoopCondition): asked before and after every cycle of run(), it ends the
// run without a cycle, or after one, and may change the backend's next input first; the cycle times
// reach it only when asked for.

#include <gtest/gtest.h>

#include <vector>

#include "locoman/runtime/cycle_loop.hpp"

namespace locoman {
namespace {

class CountingBackend : public IoBackend {
 public:
  bool read(std::uint64_t tick, CycleInput& in) override {
    in.command.stop = stop;
    stops.push_back(stop);
    return tick < 1000;
  }
  void write(const CycleOutput&) override {}
  bool stop = false;
  std::vector<bool> stops;
};

class NullController : public Controller {
 public:
  void step(const CycleInput& in, CycleOutput& out) override { out.phase = in.command.stop ? 1 : 0; }
};

/// Stops the backend's input at `stop_at`, ends after the cycle `end_after`, or before the cycle `end_before`.
class ScriptedEnd : public LoopCondition {
 public:
  ScriptedEnd(CountingBackend& b, std::uint64_t stop_at, std::uint64_t end_after, std::uint64_t end_before)
      : b_(b), stop_at_(stop_at), end_after_(end_after), end_before_(end_before) {}
  bool beforeCycle(std::uint64_t ticks) override {
    before.push_back(ticks);
    if (ticks == stop_at_) b_.stop = true;
    return ticks < end_before_;
  }
  bool afterCycle(std::uint64_t ticks, std::int64_t wall_ns, std::int64_t cpu_ns) override {
    after.push_back(ticks);
    untimed = untimed && wall_ns == 0 && cpu_ns == 0;
    return ticks < end_after_;
  }
  std::vector<std::uint64_t> before, after;
  bool untimed = true;

 private:
  CountingBackend& b_;
  std::uint64_t stop_at_, end_after_, end_before_;
};

TEST(CycleLoopCondition, EndsAfterTheCycleItSaysAndChangesTheNextInput) {
  CountingBackend backend;
  NullController controller;
  ScriptedEnd end(backend, 3, 5, 100);
  LoopOptions o;
  o.max_ticks = 100;
  o.condition = &end;
  CycleLoop loop(backend, controller, o);
  const LoopStats s = loop.run();
  EXPECT_EQ(s.ticks, 5u);
  EXPECT_EQ(end.before, (std::vector<std::uint64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(end.after, (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  // The stop set before cycle 3 is in cycle 3's input.
  EXPECT_EQ(backend.stops, (std::vector<bool>{false, false, false, true, true}));
  EXPECT_TRUE(end.untimed);  // no clock read unless asked for
}

TEST(CycleLoopCondition, EndsBeforeACycleAndWithinMaxTicks) {
  CountingBackend backend;
  NullController controller;
  ScriptedEnd before(backend, 99, 99, 2);
  LoopOptions o;
  o.max_ticks = 100;
  o.condition = &before;
  CycleLoop loop(backend, controller, o);
  EXPECT_EQ(loop.run().ticks, 2u);
  EXPECT_EQ(before.before.size(), 3u);  // asked once more, then no cycle

  CountingBackend b2;
  ScriptedEnd never(b2, 999, 999, 999);
  LoopOptions o2;
  o2.max_ticks = 7;
  CycleLoop loop2(b2, controller, o2);
  loop2.options().condition = &never;  // set after construction, before run()
  EXPECT_EQ(loop2.run().ticks, 7u);
  EXPECT_EQ(never.after.size(), 7u);
}

}  // namespace
}  // namespace locoman
