// python/bind_interrupt.hpp — Ctrl-C during long C++ work (dcservo.tune, dcservo.sweep).
//
// interruptible(work) runs work() on a thread of its own, without the GIL,
// while the calling (Python) thread waits: every 50 ms it takes the GIL and
// runs Python's signal handlers (PyErr_CheckSignals). When a handler raises
// (KeyboardInterrupt), the work is asked to stop through the flag its polls
// read (io::request_interrupt: the simulation every kPollSamples samples, the
// tuner between evaluations, the sweep between runs), the thread is joined
// and the Python exception is raised: within a second, on every thread count.
// dcservo.run does the same from inside its one run (bind_run.cpp).
#pragma once

#include <chrono>
#include <csignal>
#include <future>
#include <thread>
#include <utility>

#include <pybind11/pybind11.h>

#include "dcservo/os/interrupt.hpp"

namespace dcservo::python {

template <typename Work>
auto interruptible(Work&& work) -> decltype(work()) {
  namespace py = pybind11;
  using Result = decltype(work());
  io::clear_interrupt();
  std::packaged_task<Result()> task(std::forward<Work>(work));
  std::future<Result> done = task.get_future();
  bool interrupted = false;
  {
    py::gil_scoped_release release;
    std::thread worker(std::move(task));
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      py::gil_scoped_acquire acquire;
      if (!interrupted && PyErr_CheckSignals() != 0) {
        interrupted = true;  // the exception stays set on this thread until raised below
        io::request_interrupt(SIGINT);
      }
    }
    worker.join();
  }
  io::clear_interrupt();
  if (interrupted) throw py::error_already_set();
  return done.get();
}

}  // namespace dcservo::python
