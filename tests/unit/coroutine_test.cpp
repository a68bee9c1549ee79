// Coroutine: deterministic interleaving, exceptions caught on the coroutine's
// stack, restart on the same stack, no allocation in start/resume/yield.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "locoman/core/coroutine.hpp"
#include "locoman/core/error.hpp"
#include "support/alloc_counter.hpp"

using namespace locoman;

namespace {

struct Counter {
  std::vector<int>* log;
  int id;
  int steps;
  void operator()(Coroutine& co) {
    for (int i = 0; i < steps; ++i) {
      log->push_back(id * 100 + i);
      co.yield();
    }
    log->push_back(id * 100 + 99);
  }
};

// Deep recursion with a frame that uses the stack (checks the stack is real).
int recurse(int depth) {
  volatile char buf[256];
  buf[0] = static_cast<char>(depth);
  if (depth == 0) return buf[0];
  return recurse(depth - 1) + 1 + buf[0] * 0;
}

}  // namespace

TEST(Coroutine, ResumeRunsUntilYieldAndInterleavesDeterministically) {
  std::vector<int> log;
  log.reserve(64);
  Coroutine a(64 * 1024), b(64 * 1024);
  Counter ca{&log, 1, 3}, cb{&log, 2, 2};
  a.start(ca);
  b.start(cb);
  EXPECT_TRUE(log.empty());  // start runs nothing
  EXPECT_TRUE(a.resume());
  EXPECT_TRUE(b.resume());
  EXPECT_TRUE(a.resume());
  EXPECT_TRUE(b.resume());
  EXPECT_TRUE(a.resume());
  EXPECT_FALSE(b.resume());  // b's body ends
  EXPECT_FALSE(a.resume());
  EXPECT_EQ(a.status(), Coroutine::Status::kDone);
  EXPECT_EQ(b.status(), Coroutine::Status::kDone);
  EXPECT_FALSE(a.resume());  // finished: nothing happens
  const std::vector<int> expect = {100, 200, 101, 201, 102, 299, 199};
  EXPECT_EQ(log, expect);
  EXPECT_EQ(a.yields(), 3);
  EXPECT_EQ(b.yields(), 2);
}

TEST(Coroutine, ExceptionIsCaughtInsideAndReported) {
  Coroutine co(64 * 1024);
  int reached = 0;
  auto body = [&](Coroutine& c) {
    reached = 1;
    c.yield();
    reached = 2;
    throw std::runtime_error("solver blew up");
  };
  co.start(body);
  EXPECT_TRUE(co.resume());
  EXPECT_EQ(reached, 1);
  EXPECT_NO_THROW(EXPECT_FALSE(co.resume()));  // the exception does not cross the switch
  EXPECT_EQ(reached, 2);
  EXPECT_EQ(co.status(), Coroutine::Status::kFailed);
  EXPECT_EQ(co.error(), "solver blew up");
  EXPECT_THROW(co.rethrowIfFailed(), std::runtime_error);
  // The same coroutine runs a new body afterwards, and the error is cleared.
  auto ok = [&](Coroutine&) { reached = 3; };
  co.start(ok);
  EXPECT_EQ(co.error(), "");
  EXPECT_FALSE(co.resume());
  EXPECT_EQ(reached, 3);
  EXPECT_EQ(co.status(), Coroutine::Status::kDone);
  EXPECT_NO_THROW(co.rethrowIfFailed());
}

TEST(Coroutine, MisuseIsRejected) {
  Coroutine co(64 * 1024);
  EXPECT_THROW(co.yield(), Error);  // not inside a body
  EXPECT_FALSE(co.resume());        // idle
  EXPECT_THROW(Coroutine tiny(1024), Error);
  bool nested_threw = false;
  auto body = [&](Coroutine& c) {
    try {
      c.resume();
    } catch (const Error&) {
      nested_threw = true;
    }
  };
  co.start(body);
  EXPECT_FALSE(co.resume());
  EXPECT_TRUE(nested_threw);
}

TEST(Coroutine, UsesItsOwnStackAndRestartsWithoutAllocating) {
  Coroutine co(256 * 1024);
  int result = -1;
  int yields_seen = 0;
  auto body = [&](Coroutine& c) {
    result = recurse(200);  // ~200 frames of > 256 bytes: well inside 256 KiB
    c.yield();
    result += 1;
  };
  co.start(body);  // warm-up (first use may touch lazily mapped pages)
  while (co.resume()) ++yields_seen;
  EXPECT_EQ(result, 201);
  EXPECT_EQ(yields_seen, 1);
  const long before = locoman::test::allocationCount();
  for (int i = 0; i < 10; ++i) {
    co.start(body);
    while (co.resume()) {
    }
  }
  EXPECT_EQ(locoman::test::allocationCount() - before, 0);
  EXPECT_EQ(result, 201);
}

TEST(Coroutine, ObjectsOnTheCoroutineStackSurviveSwitches) {
  Coroutine co(64 * 1024);
  std::string out;
  out.reserve(64);
  auto body = [&](Coroutine& c) {
    std::string local = "abc";  // lives on the coroutine stack (SSO) across yields
    for (int i = 0; i < 3; ++i) {
      local += static_cast<char>('0' + i);
      c.yield();
    }
    out = local;
  };
  co.start(body);
  int ticks = 0;
  while (co.resume()) ++ticks;
  EXPECT_EQ(ticks, 3);
  EXPECT_EQ(out, "abc012");
}
