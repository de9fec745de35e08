// src/options/rt_option_fields.hpp — the field lists of `dcservo rt` and `dcservo
// virtual-motor` options (command_options.hpp): the numbers the CLI takes,
// their ranges and meanings, from which the CLI11 options, `--help`, the
// checks and docs/command-options.md follow. Keys keep the option names the
// commands have always had (--lag-periods, --drop, …); the paths, endpoints
// and flags stay declared by hand in the command files.
#pragma once

#include <tuple>

#include "dcservo/parameter_fields.hpp"
#include "rt/runner.hpp"
#include "rt/virtual_motor.hpp"

namespace dcservo::rt {

inline auto fields(FieldsOf<RtOptions>) noexcept {
  using O = RtOptions;
  namespace r = ranges;
  return std::tuple{
      internal(&O::scenario_path, "SCENARIO"),
      internal(&O::hardware, "--hardware"),
      internal(&O::key_file, "--key"),
      internal(&O::controller, "--controller"),
      internal(&O::out_dir, "--out"),
      field("silent_periods", &O::silent_periods, "periods", r::closed(1, 1e6),
            "Watchdog: periods without an answer before 0 V and stop"),
      field("fault_periods", &O::fault_periods, "periods", r::closed(1, 1e6),
            "Watchdog: periods in a row with a fault before 0 V and stop"),
      field("lag_periods", &O::lag_periods, "periods", r::closed(1, 1e6),
            "Stop when the loop falls this many periods behind"),
      field("answer_timeout", &O::answer_timeout, "periods", r::unit_open,
            "Wait for the encoder at most this share of Ts"),
      field("hello_timeout", &O::hello_timeout, "s", Range{0.0, 3600.0, true, false},
            "Seconds to wait for the board's hello"),
      field("priority", &O::priority, "", r::closed(1, 99), "SCHED_FIFO priority when permitted"),
      internal(&O::realtime, "--no-realtime"),
      internal(&O::lockstep, "--lockstep"),
      internal(&O::plots, "--no-plots"),
      internal(&O::python, "--python"),
      internal(&O::quiet, "--quiet"),
  };
}

inline auto fields(FieldsOf<VirtualMotorOptions>) noexcept {
  using O = VirtualMotorOptions;
  namespace r = ranges;
  return std::tuple{
      internal(&O::scenario_path, "SCENARIO"),
      internal(&O::listen, "--listen"),
      internal(&O::key_file, "--key"),
      field("drop", &O::drop, "", Range{0.0, 1.0, false, true},
            "Drop this fraction of incoming datagrams (seeded)"),
      field("delay", &O::delay, "s", r::closed(0.0, 60.0), "Delay every answer by this many seconds"),
      field("stop_after", &O::stop_after, "requests", Range{-1.0, ranges::kInf, false, true},
            "Stop answering after N sample requests (-1: never)"),
      field("die_after", &O::die_after, "requests", Range{-1.0, ranges::kInf, false, true},
            "Kill this process (SIGKILL) at sample request N+1 (-1: never)"),
      field("fault_after", &O::fault_after, "requests", Range{-1.0, ranges::kInf, false, true},
            "Report a driver fault after N sample requests (-1: never)"),
      field("idle_timeout", &O::idle_timeout, "s", Range{0.0, 86400.0, true, false},
            "Exit after this many seconds without a datagram"),
      field("seed", &O::seed, "", r::nonnegative, "Seed of the packet dropper"),
      internal(&O::protocol_version, "--protocol-version (tests; hidden)"),
      internal(&O::realtime, "--no-realtime"),
      internal(&O::lockstep, "--lockstep"),
      internal(&O::quiet, "--quiet"),
  };
}

}  // namespace dcservo::rt
