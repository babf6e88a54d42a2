#pragma once
// Counts every heap allocation made through operator new in the test binary
// that links tests/unit/alloc_counter.cpp (it replaces the global operator
// new). For the real-time tests: "this step allocates nothing".
namespace engram::test {
/// Allocations so far, all threads.
long allocations() noexcept;
/// Allocations so far made by the calling thread only: for a step measured
/// while other threads of the test (a saver, a DDS listener) may allocate.
long allocations_on_this_thread() noexcept;
}  // namespace engram::test
