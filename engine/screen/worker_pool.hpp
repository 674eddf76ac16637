// The threads a scan and its thresholds run on: one pool per process, its threads
// created once and then reused, instead of fresh threads per scan and per pass, and
// left waiting when the process ends (never joined: that cost every run 0.4 ms).
//
// Why: on this project's virtual machines a thread created when a scan starts began
// its first column chunk up to 1.5 ms after the calling thread (its stack faulted in
// page by page, a hypervisor round trip each), in about half of the runs; that is
// 7 % of a 1,000,000-row screen. start_workers() creates the threads, and touches the
// first 64 KiB of their stacks, early (the command line calls it before it opens the
// dataset), so they are ready by the time the first scan needs them.
//
// Each task of a run has a CPU of its own while the run lasts, when the caller may use
// at least as many CPUs as the run has tasks: the scheduler otherwise often woke the
// pool thread on the caller's CPU and left the two sharing it for several
// milliseconds (per-event CPU timelines: a median 7.7 ms of a 20 ms screen, and a
// thread migrated in 26 of 40 runs). Pinned, a 1,000,000-row screen's median is 19.8 ms
// as a fresh process against 23.3 ms unpinned, and 14.4 against 17.9 ms in process
// (docs/benchmarks.md, "Screening").
#pragma once

#include <cstddef>
#include <functional>

namespace mountscreen::screen {

// Creates the pool's threads now (hardware_concurrency - 1 of them) unless they exist.
// Optional: run_parallel starts them itself. Thread-safe.
void start_workers();

// Runs task(0), ..., task(n - 1) side by side and returns when every one has ended:
// task(0) on the calling thread, the others on pool threads (the pool grows to n - 1
// threads when it has fewer). Each index runs exactly once, on one thread. The first
// exception, by index, is rethrown once all have ended. Calls from different threads
// take turns; a task must not call run_parallel itself.
//
// Where the tasks run: with n >= 2 and at least n CPUs in the caller's affinity mask,
// task 0 stays on the CPU the caller is on and task i gets the i-th other CPU of the
// mask, each pinned to it; the caller's mask is given back before the call returns
// (pool threads stay pinned until their next task). Otherwise every task may run on
// any CPU of the caller's mask. Placement is best effort and never changes results.
void run_parallel(std::size_t n, const std::function<void(std::size_t)>& task);

}  // namespace mountscreen::screen
