#pragma once
// Counts global heap allocations: tests/support/alloc_counter.cpp replaces the
// global operator new/delete of the test programs it is linked into (the unit
// and integration test programs, CMakeLists.txt). Measure a section with
//   const long before = test::allocationCount(); ...; allocationCount() - before

namespace locoman::test {
/// Calls of the global operator new / new[] since the program started.
long allocationCount();
}  // namespace locoman::test
