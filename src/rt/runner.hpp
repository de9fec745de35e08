// src/rt/runner.hpp — `dcservo rt`: the scenario's first controller against
// hardware in real time (docs/model.md §14, docs/hardware.md).
//
// Before anything reaches the hardware: the scenario loads, the endpoint
// parses (a non-loopback UDP address needs --key; a key file must be one),
// the controller's step cost (median of 2000 updates) is below Ts, and the
// board's hello matches protocol version and sample time with counts_per_rev
// in 1 to 2^31 − 1; otherwise ConfigError (exit 2) and nothing is written. Then 20 warm-up reads (no
// voltage), and each period k:
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until t₀ + k·Ts, one
// HardwareLoop step (hardware_loop.hpp: read, compute, write), the row into
// a preallocated ring read by a writer thread (log.csv); no allocation and
// no file I/O in the periodic thread. SCHED_FIFO + mlockall when permitted.
// Overrun policy: a sample whose work ends after the next period's start is
// an overrun; the next sample starts at once (no sample is skipped, t_k stays
// k·Ts); more than `lag_periods` periods behind schedule stops the run.
// Stops (0 V written, bye sent, log and summary written, exit 1): the
// watchdog (hardware silent or faulted for a few periods), SIGINT/SIGTERM,
// the lag limit, a failed write of log.csv (the rows written are kept).
// Divergence (include/dcservo/divergence.hpp, as `run`: a non-finite measured
// state, counts beyond ±2^53, or |θ_d − θ_m| > 100 rad) stops the same way
// with exit 3. A completed run exits 0.
// Lockstep (`lockstep`, for a simulated board that keeps its own simulated
// time, e.g. the simavr Arduino or a `virtual-motor --lockstep`): no sleep,
// period k starts as soon as voltage k−1 is written, each answer is awaited
// up to hello_timeout [s] of the wall clock, and there are no overruns or lag.
#pragma once

#include <filesystem>
#include <string>

#include "dcservo/os/process.hpp"

namespace dcservo::rt {

struct RtOptions {
  std::string scenario_path;
  std::string hardware;
  std::string key_file;  // --key: authenticate the UDP link (required off loopback)
  std::string controller;  // --controller NAME: which of the scenario's controllers runs ("": the first)
  std::filesystem::path out_dir = "results/rt";
  int silent_periods = 20;
  int fault_periods = 10;
  int lag_periods = 50;         // --lag-periods: the most periods behind schedule
  double answer_timeout = 0.8;  // --answer-timeout [periods]: share of Ts to wait for the encoder
  double hello_timeout = 2.0;   // --hello-timeout [s]
  int priority = 80;
  bool realtime = true;
  bool lockstep = false;  // period k starts once voltage k−1 is written; answers awaited up to hello_timeout
  bool plots = true;
  std::string python = io::kDefaultPython;
  bool quiet = false;
};

int run_rt(const RtOptions& options);

}  // namespace dcservo::rt
