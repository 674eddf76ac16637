// Ctrl-C during a long engine call. Python sees a signal only when its main thread
// runs Python code, which a call into the engine does not: a Ctrl-C in a notebook
// would wait for the call to return. So the engine's work runs on a thread of its own
// while the calling thread waits without the GIL and checks Python's signals every
// 50 ms (PyErr_CheckSignals, which acts only in the main thread). A signal whose
// handler raises (KeyboardInterrupt) requests the stop of `executor`, the executor of
// the call's work (exec::Executor::request_stop: its loops stop between chunks); once
// the work has stopped, that Python exception propagates. Otherwise the work's own
// exception, if any, is rethrown on the calling thread.
//
// Called with the GIL held; `work` runs without it and must not touch Python objects.
#pragma once

#include <pybind11/pybind11.h>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "engine/exec/executor.hpp"

namespace mountscreen::python {

template <class Work>
void run_interruptible(exec::Executor& executor, Work&& work) {
  namespace py = pybind11;
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  std::exception_ptr error;
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      error = std::current_exception();
    }
    const std::lock_guard lock(mutex);
    done = true;
    finished.notify_all();
  });
  bool interrupted = false;
  for (;;) {
    {
      py::gil_scoped_release release;
      std::unique_lock lock(mutex);
      if (finished.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
    }
    if (!interrupted && PyErr_CheckSignals() != 0) {
      interrupted = true;  // the Python error stays set until it is thrown below
      executor.request_stop();
    }
  }
  worker.join();
  if (interrupted) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
}

}  // namespace mountscreen::python
