// The threads a scan and its thresholds run on: one pool per process, its threads
// created once and then reused, instead of fresh threads per scan and per pass.
//
// Why: on this project's virtual machines a thread created when a scan starts began
// its first column chunk up to 1.5 ms after the calling thread (its stack faulted in
// page by page, a hypervisor round trip each), in about half of the runs; that is
// 7 % of a 1,000,000-row screen. start_workers() creates the threads, and touches the
// first 64 KiB of their stacks, early (the command line calls it before it opens the
// dataset), so they are ready by the time the first scan needs them.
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
void run_parallel(std::size_t n, const std::function<void(std::size_t)>& task);

}  // namespace mountscreen::screen
