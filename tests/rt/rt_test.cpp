// Tests of `dcservo rt` against `dcservo virtual-motor` in another process
// (docs/model.md §14, docs/hardware.md), 1–2 s runs at Ts = 1 ms:
// PID and adaptive SMC track the paper sine close to the simulation of the
// same scenario; the log is a docs/model.md §11 log (columns, even spacing);
// the watchdog commands 0 V and exits non-zero with log and summary intact
// when the motor dies, stops answering or keeps reporting a fault; 1 %
// packet loss is counted and the run completes; SIGINT stops the run the
// same way; in lockstep the loop matches the simulation and its log
// identifies the plant; bad input (endpoint, port in use, protocol version, sample time,
// a controller too slow for its period) exits 2, writes nothing and sends
// nothing beyond the hello. Issue 24: a stranger on 127.0.0.1 cannot drive
// the motor (sessions); datagrams with a wrong tag are ignored; a key is
// required off loopback and must be private; a board's counts_per_rev ≥ 2^31
// is refused; a stuck absurd encoder is a divergence stop (exit 3); a full
// disk (RLIMIT_FSIZE) stops at 0 V with the rows written kept (exit 1); a
// serial path that is not a device is refused and left alone.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "rt/auth_key.hpp"
#include "rt/protocol.hpp"

extern char** environ;

#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
namespace io = dcservo::io;
namespace rt = dcservo::rt;

using dcservo::test::read;

/// A free UDP port on 127.0.0.1 (bound, read, released).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

/// A child process running the CLI with stdout and stderr in files.
struct Child {
  pid_t pid = -1;
  fs::path err;
  int wait() {
    int status = 0;
    ::waitpid(pid, &status, 0);
    pid = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  ~Child() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

/// The RMS tracking error [deg] of a simulated run's trace from the measured angle (as the runner).
template <class Trace>
double measured_rms_deg(const Trace& trace) {
  const auto& ref = trace.column("theta_ref_rad");
  const auto& meas = trace.column("theta_meas_rad");
  double sum_sq = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) sum_sq += (ref[k] - meas[k]) * (ref[k] - meas[k]);
  return std::sqrt(sum_sq / double(ref.size())) * 180.0 / M_PI;
}
/// The same for the scenario file's simulation (its first controller).
double simulated_rms_deg(const fs::path& sc) {
  return measured_rms_deg(io::run_controller<double>(io::load_scenario_file(sc.string()), 0, true).trace);
}

class RtTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = dcservo::test::fresh_test_folder("rt_test");
    port_ = free_port();
  }
  void spawn(Child& c, const std::string& tag, std::vector<std::string> args) const {
    args.insert(args.begin(), DCSERVO_CLI);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    c.err = dir_ / (tag + ".err");
    posix_spawn_file_actions_addopen(&fa, 1, (dir_ / (tag + ".out")).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_EQ(posix_spawn(&c.pid, DCSERVO_CLI, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
  }
  fs::path scenario(const std::string& controller, double duration_s = 1.5, double ts = 0.001,
                    const std::string& file = "scenario.toml") const {
    const fs::path p = dir_ / file;
    std::ofstream(p) << "name = \"paper sine\"\nduration_s = " << duration_s << "\nsample_time_s = " << ts
                     << "\n[plant]\npreset = \"qube-servo-2\"\n[sensor]\nmodel = \"encoder\"\n"
                     << "[reference]\ntype = \"sine\"\namplitude_rad = 1.5707963267948966\nfrequency_hz = 0.5\n"
                     << "[[controller]]\n" << controller;
    return p;
  }
  std::string endpoint() const { return "udp://127.0.0.1:" + std::to_string(port_); }
  /// Starts the virtual motor with extra options.
  void motor(Child& c, const fs::path& sc, std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {"virtual-motor", sc.string(), "--listen", endpoint()};
    args.insert(args.end(), extra.begin(), extra.end());
    if (std::find(args.begin(), args.end(), "--idle-timeout") == args.end()) args.insert(args.end(), {"--idle-timeout", "3"});
    spawn(c, "motor", args);
  }
  int rt(const fs::path& sc, std::vector<std::string> extra = {}) const {
    Child c;
    std::vector<std::string> args = {"rt", sc.string(), "--hardware", endpoint(), "--out", out().string(), "--no-plots"};
    args.insert(args.end(), extra.begin(), extra.end());
    spawn(c, "rt", args);
    return c.wait();
  }
  fs::path out() const { return dir_ / "out"; }
  json summary() const { return json::parse(read(out() / "summary.json")); }
  std::string rt_err() const { return read(dir_ / "rt.err"); }

  /// log.csv as a docs/model.md §11 log: the columns, one row per sample, t_s = k·Ts.
  std::vector<std::vector<double>> check_log(std::size_t rows, double ts, int counts_per_output_rev = 2048) const {
    std::ifstream in(out() / "log.csv");
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header.rfind("t_s,voltage_v,encoder_counts,angle_rad,", 0), 0u) << header;
    std::vector<std::vector<double>> data;
    for (std::string line; std::getline(in, line);) {
      std::vector<double> row;
      std::stringstream s(line);
      for (std::string cell; std::getline(s, cell, ',');) row.push_back(std::strtod(cell.c_str(), nullptr));
      data.push_back(row);
    }
    EXPECT_EQ(data.size(), rows);
    for (std::size_t k = 0; k < data.size(); ++k) {
      EXPECT_NEAR(data[k][0], double(k) * ts, 1e-9) << "row " << k;
      EXPECT_EQ(data[k][2], std::round(data[k][2])) << "row " << k;  // integer counts
      EXPECT_NEAR(data[k][3], data[k][2] * 2 * M_PI / counts_per_output_rev, 1e-6) << "row " << k;
      if (::testing::Test::HasFailure()) break;
    }
    return data;
  }

  fs::path dir_;
  int port_ = 0;
};

class Tracking : public RtTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(Tracking, AgainstTheVirtualMotorNearTheSimulation) {
  const fs::path sc = scenario(GetParam());
  Child m;
  motor(m, sc);
  // A shared, loaded test machine can stall a process for tens of ms: a long watchdog here.
  ASSERT_EQ(rt(sc, {"--silent-periods", "200", "--lag-periods", "1000"}), 0) << rt_err();
  EXPECT_EQ(m.wait(), 0);  // the bye ends the motor
  const json s = summary();
  SCOPED_TRACE(s.dump(1));
  const io::Scenario loaded = io::load_scenario_file(sc.string());
  const double simulated = io::run_controller<double>(loaded, 0, false).figures.rms_error_deg;
  const double real = s["figures"]["rms_error_deg"];
  // How close a clocked run tracks depends on the machine: a stall of a shared
  // VM holds a voltage for many periods. The bound (generous: a few stalls cost
  // a few tenths of a degree, docs/performance.md) applies to runs with at most
  // 1 % of the periods overrun or unanswered; the lockstep test below checks the
  // loop's arithmetic exactly whatever the timing.
  const std::uint64_t late = s["timing"]["overruns"].get<std::uint64_t>() + s["link"]["lost"].get<std::uint64_t>();
  if (late <= 15) {
    EXPECT_LT(real, 3.0 * simulated + 1.0) << "simulated " << simulated;
    EXPECT_GT(real, 0.3 * simulated);
  } else {
    std::cout << "note: " << late << " of 1500 periods overrun or unanswered; tracking bound not checked (rms "
              << real << " deg, simulated " << simulated << ")\n";
  }
  for (const char* key : {"samples", "overruns", "period_jitter_p50_us", "period_jitter_p99_us", "period_jitter_max_us"})
    EXPECT_TRUE(s["timing"].contains(key)) << key;
  EXPECT_EQ(s["timing"]["samples"], 1500);
  EXPECT_TRUE(s["stop"]["completed"]);
  check_log(1500, 0.001);
}

// The adaptive SMC runs with the robust estimator: with the paper's RLS the
// run is bimodal against the virtual motor (docs/hardware.md, "Known
// limits": about 1 run in 12 ends in a limit cycle of 8–10° instead of the
// simulated 1.8°, depending on the phase of the two processes' clocks),
// which no bound on one run can tell from a broken loop.
INSTANTIATE_TEST_SUITE_P(Controllers, Tracking,
                         ::testing::Values("type = \"pid\"\nname = \"pid\"\nkp = 5.5\nki = 10.0\nkd = 0.25\n",
                                           "type = \"smc-adaptive\"\nname = \"smc\"\n"
                                           "[controller.estimator]\nmethod = \"robust\"\n"),
                         [](const auto& p) { return p.index == 0 ? "pid" : "smc_adaptive"; });

// In lockstep the motor advances one period per request, so the loop's
// arithmetic is the simulation's whatever the two processes' timing: the
// measured RMS error matches the simulated one (the voltage travels as a
// 32-bit float), and `dcservo identify` reads the rt log (a docs/model.md §11
// log) and finds the plant's A and B within the closed-loop bound of 10 %.
TEST_F(RtTest, LockstepMatchesTheSimulationAndItsLogIdentifiesThePlant) {
  const fs::path sc = scenario("type = \"pid\"\nname = \"pid\"\nkp = 5.5\nki = 10.0\nkd = 0.25\n");
  Child m;
  motor(m, sc, {"--lockstep"});
  ASSERT_EQ(rt(sc, {"--silent-periods", "200", "--lag-periods", "1000"}), 0) << rt_err();
  EXPECT_EQ(m.wait(), 0);
  const json s = summary();
  SCOPED_TRACE(s.dump(1));
  check_log(1500, 0.001);
  const io::Scenario loaded = io::load_scenario_file(sc.string());
  // The runner's figures use the measured angle: so does this one.
  const double simulated = simulated_rms_deg(sc);
  // A request answered after its deadline (the motor process descheduled) is
  // lost: that period's controller has no new reading, so the bound widens.
  const double bound = s["link"]["lost"] == 0 ? 0.001 : 0.1;
  EXPECT_NEAR(s["figures"]["rms_error_deg"].get<double>(), simulated, bound * simulated);

  Child id;
  spawn(id, "identify", {"identify", (out() / "log.csv").string(), "--out", (dir_ / "id").string(), "--no-plots",
                         "--quiet"});
  ASSERT_EQ(id.wait(), 0) << read(dir_ / "identify.err");
  const json ident = json::parse(read(dir_ / "id" / "identification.json"));
  const double a_true = loaded.motor.first_order_a_per_s();
  const double b_true = loaded.motor.first_order_b_rad_per_s2_per_v();
  EXPECT_NEAR(ident["a_per_s"].get<double>(), a_true, 0.1 * a_true) << ident.dump(1);
  EXPECT_NEAR(ident["b_rad_per_s2_per_v"].get<double>(), b_true, 0.1 * b_true) << ident.dump(1);
}


// Both sides in lockstep over the serial protocol (version 2, the session
// id on every line): `virtual-motor --lockstep --listen serial://PATH` on a
// pty, `rt --lockstep --hardware serial://PATH`. Nothing depends on timing,
// so every answer arrives and the loop computes the simulation's arithmetic,
// the voltage rounded to whole millivolts (the line's unit), so the measured
// RMS error of a PID agrees to 10⁻³ relative. The board's hello carries the
// counts per output turn: with an encoder on the motor shaft of a gearbox,
// N times the encoder's own (the host reads the board's counts against it).
class SerialLockstep : public RtTest {
 protected:
  void matches_the_simulation(const fs::path& sc, int counts_per_output_rev) {
    const fs::path tty = dir_ / "board.tty";
    Child m;
    spawn(m, "motor", {"virtual-motor", sc.string(), "--lockstep", "--listen", "serial://" + tty.string(),
                       "--idle-timeout", "5", "--no-realtime"});
    for (int n = 0; n < 200 && !fs::is_symlink(tty); ++n) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_TRUE(fs::is_symlink(tty)) << read(m.err);
    Child r;
    spawn(r, "rt", {"rt", sc.string(), "--lockstep", "--hardware", "serial://" + tty.string() + "?baud=1000000",
                    "--out", out().string(), "--no-plots", "--no-realtime"});
    ASSERT_EQ(r.wait(), 0) << rt_err();
    EXPECT_EQ(m.wait(), 0) << read(m.err);
    const json s = summary();
    SCOPED_TRACE(s.dump(1));
    EXPECT_EQ(s["hardware"]["protocol_version"], 2);
    EXPECT_EQ(s["hardware"]["counts_per_rev"], counts_per_output_rev);
    EXPECT_EQ(s["link"]["lost"], 0);
    EXPECT_EQ(s["link"]["answers"], 1500);
    EXPECT_EQ(s["timing"]["overruns"], 0);
    EXPECT_TRUE(s["timing"]["lockstep"].get<bool>());
    const io::Scenario loaded = io::load_scenario_file(sc.string());
    const auto sim = io::run_controller<double>(loaded, 0, true);
    const auto& meas = sim.trace.column("theta_meas_rad");
    const double simulated = measured_rms_deg(sim.trace);
    EXPECT_NEAR(s["figures"]["rms_error_deg"].get<double>(), simulated, 1e-3 * simulated);
    // Sample by sample: the counts the board answered are the simulation's encoder
    // to within one count (the millivolt rounding moves θ across a count edge now
    // and then: about 6 % of the rows of the ungeared run).
    const std::vector<std::vector<double>> log = check_log(1500, 0.001, counts_per_output_rev);
    for (std::size_t k = 0; k < log.size() && k < meas.size(); ++k)
      ASSERT_LE(std::abs(log[k][2] - std::round(meas[k] / (2 * M_PI / counts_per_output_rev))), 1.0) << "row " << k;
  }
};

TEST_F(SerialLockstep, OverTheSerialLineMatchesTheSimulation) {
  matches_the_simulation(scenario("type = \"pid\"\nname = \"pid\"\nkp = 5.5\nki = 10.0\nkd = 0.25\n"), 2048);
}

TEST_F(SerialLockstep, AMotorSideEncoderBehindAGearboxMatchesTheSimulation) {
  const fs::path sc = dir_ / "geared.toml";
  std::ofstream(sc) << "name = \"geared\"\nduration_s = 1.5\nsample_time_s = 0.001\n"
                    << "[plant]\npreset = \"qube-servo-2\"\ngear_ratio = 10.0\n"
                    << "[sensor]\nmodel = \"encoder\"\nmount = \"motor\"\ncounts_per_rev = 512\n"
                    << "[reference]\ntype = \"sine\"\namplitude_rad = 0.5\nfrequency_hz = 0.5\n"
                    << "[[controller]]\ntype = \"pid\"\nname = \"pid\"\nkp = 20.0\nki = 10.0\nkd = 1.0\n";
  matches_the_simulation(sc, 10 * 512);
}

TEST_F(RtTest, KilledMotorGivesZeroVoltsAndANonZeroExit) {
  const fs::path sc = scenario("type = \"pid\"\n");
  Child m;
  motor(m, sc, {"--die-after", "400"});
  EXPECT_EQ(rt(sc, {"--silent-periods", "60"}), 1);  // 60 ms: longer than the VM's usual stalls, within 100 ms
  EXPECT_EQ(m.wait(), 128 + SIGKILL);
  EXPECT_NE(rt_err().find("stopped answering"), std::string::npos) << rt_err();
  const json s = summary();
  EXPECT_EQ(s["stop"]["reason"], "hardware_silent");
  EXPECT_FALSE(s["stop"]["completed"]);
  EXPECT_LT(s["stop"]["last_answer_to_zero_volt_ms"].get<double>(), 100.0);
  const std::size_t rows = s["timing"]["samples"];
  EXPECT_GE(rows, 400u);
  EXPECT_LT(rows, 1500u);
  const auto log = check_log(rows, 0.001);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back()[1], 0.0);  // the last row holds 0 V
}

TEST_F(RtTest, JitterFigureOrANoticeWithTheDataKept) {
  const fs::path sc = scenario("type = \"pid\"\n", 0.3);
  {
    Child m;
    motor(m, sc);
    Child r;
    spawn(r, "rt", {"rt", sc.string(), "--hardware", endpoint(), "--out", out().string(), "--silent-periods", "200"});
    ASSERT_EQ(r.wait(), 0) << rt_err();
  }
  EXPECT_EQ(summary()["timing"]["figure"], "fig_jitter.png");
  EXPECT_TRUE(fs::exists(out() / "fig_jitter.png"));
  fs::remove_all(out());
  Child m;
  motor(m, sc);
  Child r;
  spawn(r, "rt", {"rt", sc.string(), "--hardware", endpoint(), "--out", out().string(), "--silent-periods", "200",
                  "--python", "/nonexistent/python3"});
  ASSERT_EQ(r.wait(), 0) << rt_err();
  EXPECT_TRUE(summary()["timing"]["figure"].is_null());
  EXPECT_NE(rt_err().find("jitter figure was not drawn"), std::string::npos) << rt_err();
  check_log(300, 0.001);
}

TEST_F(RtTest, SilentMotorTripsTheWatchdog) {
  const fs::path sc = scenario("type = \"smc-adaptive\"\n");
  Child m;
  motor(m, sc, {"--stop-after", "300"});  // rt's 20 warm-up reads are requests too
  EXPECT_EQ(rt(sc, {"--silent-periods", "5"}), 1);
  EXPECT_EQ(m.wait(), 0);  // still alive: it got the bye
  const json s = summary();
  EXPECT_EQ(s["stop"]["reason"], "hardware_silent");
  const std::size_t rows = s["timing"]["samples"];
  const std::size_t answers = s["link"]["answers"], lost = s["link"]["lost"];
  EXPECT_LE(rows, 285u);
  EXPECT_LE(answers, 280u);
  EXPECT_EQ(answers + lost, rows);  // every request answered in time or lost
  EXPECT_GE(lost, 5u);
  const auto log = check_log(rows, 0.001);
  ASSERT_GE(log.size(), 5u);
  for (std::size_t k = log.size() - 5; k < log.size(); ++k) EXPECT_EQ(log[k][17], 1.0) << "row " << k;  // link_status
  EXPECT_EQ(log.back()[1], 0.0);
}

TEST_F(RtTest, PersistentFaultStops) {
  const fs::path sc = scenario("type = \"pid\"\n");
  Child m;
  motor(m, sc, {"--fault-after", "200"});  // counted from the 20 warm-up reads
  EXPECT_EQ(rt(sc, {"--fault-periods", "3", "--silent-periods", "200"}), 1);
  m.wait();
  const json s = summary();
  EXPECT_EQ(s["stop"]["reason"], "hardware_fault");
  EXPECT_NE(rt_err().find("fault"), std::string::npos) << rt_err();
  EXPECT_GE(s["timing"]["samples"].get<int>(), 183);
  EXPECT_LE(s["timing"]["samples"].get<int>(), 200);
}

TEST_F(RtTest, OnePercentLossIsCountedAndTheRunCompletes) {
  const fs::path sc = scenario("type = \"pid\"\n", 2.0);
  Child m;
  motor(m, sc, {"--drop", "0.01", "--seed", "7"});
  ASSERT_EQ(rt(sc, {"--silent-periods", "200"}), 0) << rt_err();
  m.wait();
  const json s = summary();
  EXPECT_TRUE(s["stop"]["completed"]);
  EXPECT_GE(s["link"]["lost"].get<int>(), 5);   // ≈ 20 of 2000 requests dropped, plus late answers
  EXPECT_LE(s["link"]["lost"].get<int>(), 200);
  check_log(2000, 0.001);
}

TEST_F(RtTest, SigintStopsWithLogAndSummary) {
  const fs::path sc = scenario("type = \"pid\"\n", 20.0);
  Child m;
  motor(m, sc);
  Child r;
  spawn(r, "rt", {"rt", sc.string(), "--hardware", endpoint(), "--out", out().string(), "--no-plots"});
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  ::kill(r.pid, SIGINT);
  EXPECT_EQ(r.wait(), 1);
  m.wait();
  const json s = summary();
  EXPECT_EQ(s["stop"]["reason"], "SIGINT");
  const std::size_t rows = s["timing"]["samples"];
  EXPECT_GT(rows, 0u);
  EXPECT_LT(rows, 20000u);
  const auto log = check_log(rows, 0.001);
}

/// A UDP socket on the test's port that records whether anything arrived.
struct Listener {
  explicit Listener(int port) {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  ~Listener() { ::close(fd); }
  bool received() const {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0;
  }
  int fd = -1;
};

TEST_F(RtTest, BadInputExitsTwoAndWritesNothing) {
  const fs::path sc = scenario("type = \"pid\"\n");
  // Malformed endpoints.
  for (const char* e : {"udp://127.0.0.1", "udp://127.0.0.1:70000", "udp://host:1", "tcp://127.0.0.1:5"}) {
    Child c;
    spawn(c, "rt", {"rt", sc.string(), "--hardware", e, "--out", out().string()});
    EXPECT_EQ(c.wait(), 2) << e;
    EXPECT_NE(rt_err().find("--hardware"), std::string::npos) << rt_err();
  }
  EXPECT_FALSE(fs::exists(out()));
  {  // A controller that cannot run at its period: nothing reaches the hardware.
    Listener l(port_);
    EXPECT_EQ(rt(scenario("type = \"smc-adaptive\"\n", 0.001, 1e-8, "fast.toml")), 2);
    EXPECT_NE(rt_err().find("cannot run in real time"), std::string::npos) << rt_err();
    EXPECT_FALSE(l.received());
  }
  {  // Port in use.
    Listener l(port_);
    Child m;
    motor(m, sc);
    EXPECT_EQ(m.wait(), 2);
    EXPECT_NE(read(m.err).find("in use"), std::string::npos) << read(m.err);
  }
  {  // Another protocol version.
    Child m;
    motor(m, sc, {"--protocol-version", "9", "--idle-timeout", "1"});
    EXPECT_EQ(rt(sc), 2);
    EXPECT_NE(rt_err().find("protocol version 9"), std::string::npos) << rt_err();
  }
  {  // Another sample time.
    const fs::path other = dir_ / "other.toml";
    scenario("type = \"pid\"\n", 1.0, 0.002, "other.toml");
    Child m;
    motor(m, other, {"--idle-timeout", "1"});
    EXPECT_EQ(rt(sc), 2);
    EXPECT_NE(rt_err().find("sample_time_s"), std::string::npos) << rt_err();
  }
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(RtTest, ControllerOptionChoosesWhichControllerRuns) {
  const fs::path sc = scenario("type = \"lqr\"\nname = \"lqr\"\n[[controller]]\ntype = \"pid\"\nname = \"pid\"\n", 0.3);
  {  // An unknown name: status 2 with a suggestion, nothing sent or written.
    Listener l(port_);
    EXPECT_EQ(rt(sc, {"--controller", "pdi"}), 2);
    EXPECT_NE(rt_err().find("did you mean 'pid'"), std::string::npos) << rt_err();
    EXPECT_NE(rt_err().find("lqr, pid"), std::string::npos) << rt_err();
    EXPECT_FALSE(l.received());
    EXPECT_FALSE(fs::exists(out()));
  }
  Child m;
  motor(m, sc, {"--lockstep"});
  ASSERT_EQ(rt(sc, {"--controller", "pid", "--silent-periods", "200", "--lag-periods", "1000"}), 0) << rt_err();
  EXPECT_EQ(m.wait(), 0);
  EXPECT_NE(rt_err().find("controller 'pid' (pid)"), std::string::npos) << rt_err();
  EXPECT_EQ(summary()["controller"]["name"], "pid");
}

// ---- Issue 24: the link trusts only its peer; rt stops runaways and checks its log writes. ----

/// What virtual-motor reported for one counter in its stats line ("NAME N"), or -1.
long long motor_stat(const std::string& err, const std::string& name) {
  const auto at = err.rfind(name + " ");
  if (at == std::string::npos) return -1;
  return std::atoll(err.c_str() + at + name.size() + 1);
}

/// A UDP socket on 127.0.0.1 (any port) that sends datagrams of the protocol.
struct Socket {
  Socket() {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  ~Socket() { ::close(fd); }
  void send_to(int port, const rt::Message& m, const rt::AuthKey* key = nullptr) const {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    unsigned char out[rt::kMaxMessageBytes];
    ::sendto(fd, out, rt::encode(m, out, key), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  bool received() const {
    pollfd p{fd, POLLIN, 0};
    return ::poll(&p, 1, 0) > 0;
  }
  int fd = -1;
};

/// A process on 127.0.0.1 that does not know the session: +5 V with far-ahead
/// sequences under random session ids (and 0), sample requests, byes, and a
/// stranger's hello every 20th datagram, one datagram per 0.5 ms until `stop`.
struct Attacker {
  Attacker(int port, const rt::AuthKey* key = nullptr) : port_(port), key_(key) {}
  void start() {
    thread_ = std::thread([this] {
      std::mt19937_64 rng(24);
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);  // stops by itself
      for (std::uint32_t n = 0; !stop.load() && std::chrono::steady_clock::now() < give_up; ++n) {
        rt::Message m;
        m.session_id = n % 7 == 0 ? 0 : rng();
        m.sequence = 1'000'000u + 1000u * n;
        if (n % 20 == 0) {
          m.type = rt::MessageType::hello;
          m.sample_time_ns = 1'000'000;
          ++hellos;
        } else if (n % 50 == 25) {
          m.type = rt::MessageType::bye;
        } else if (n % 10 == 5) {
          m.type = rt::MessageType::sample_request;
        } else {
          m.type = rt::MessageType::voltage;
          m.voltage_v = 5.0f;
        }
        socket.send_to(port_, m, key_);
        ++sent;
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    });
  }
  ~Attacker() {
    stop = true;
    if (thread_.joinable()) thread_.join();
  }
  void finish() {
    stop = true;
    if (thread_.joinable()) thread_.join();
  }
  Socket socket;
  std::atomic<bool> stop{false};
  std::atomic<long long> sent{0}, hellos{0};

 private:
  int port_;
  const rt::AuthKey* key_;
  std::thread thread_;
};

/// Waits until `file` contains `text` (at most 10 s).
bool wait_for_text(const fs::path& file, const std::string& text) {
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < give_up) {
    if (read(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// Another process on 127.0.0.1 sends +5 V with far-ahead sequences, byes,
// sample requests and a stranger's hello through the whole run: none belongs
// to the session, so the lockstep run computes what the simulation computes,
// the stranger gets no answer, and the motor counts every datagram it refused.
TEST_F(RtTest, AStrangerOnLoopbackCannotDriveTheMotor) {
  const fs::path sc = scenario("type = \"pid\"\nname = \"pid\"\nkp = 5.5\nki = 10.0\nkd = 0.25\n");
  Child m;
  motor(m, sc, {"--lockstep"});
  Attacker attacker(port_);
  Child r;
  spawn(r, "rt", {"rt", sc.string(), "--hardware", endpoint(), "--out", out().string(), "--no-plots",
                  "--silent-periods", "200", "--lag-periods", "1000"});
  ASSERT_TRUE(wait_for_text(dir_ / "rt.err", "rt: controller")) << rt_err();  // the session is bound
  attacker.start();
  const int status = r.wait();
  attacker.finish();
  EXPECT_EQ(status, 0) << rt_err();
  EXPECT_EQ(m.wait(), 0);
  const std::string motor_err = read(m.err);
  const json s = summary();
  SCOPED_TRACE(s.dump(1) + "\n" + motor_err);
  check_log(1500, 0.001);
  const double simulated = simulated_rms_deg(sc);
  const double bound = s["link"]["lost"] == 0 ? 0.001 : 0.1;
  std::cout << "[ attacker ] sent " << attacker.sent << " datagrams (" << attacker.hellos << " hellos); rms "
            << s["figures"]["rms_error_deg"].get<double>() << " deg, simulated " << simulated << " deg\n";
  EXPECT_NEAR(s["figures"]["rms_error_deg"].get<double>(), simulated, bound * simulated);
  EXPECT_FALSE(attacker.socket.received());  // no hello_reply, no sample to the stranger
  EXPECT_GE(attacker.sent.load(), 300);
  EXPECT_GE(motor_stat(motor_err, "refused hellos"), 5);
  // The stranger's datagrams were refused and counted; those sent after the motor's exit (while rt
  // writes its summary) reach no one, hence a half and not all.
  EXPECT_GE(motor_stat(motor_err, "rejected_datagrams"), attacker.sent.load() / 2);
  EXPECT_LE(motor_stat(motor_err, "rejected_datagrams"), attacker.sent.load());
  // Counters that cannot wrap: at most one per request of the run.
  EXPECT_LE(motor_stat(motor_err, "lost commands"), 1520);
  EXPECT_LE(s["link"]["lost"].get<long long>(), 1500);
}

/// A board in a thread of the test (protocol version 2, no key): answers the
/// hello with `counts_per_rev` and every sample request with `counts`;
/// records what the host sent. Stops at a bye or after 10 s.
struct FakeBoard {
  FakeBoard(std::uint32_t counts_per_rev, std::int64_t counts) {
    thread_ = std::thread([this, counts_per_rev, counts] {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (std::chrono::steady_clock::now() < give_up) {
        pollfd p{socket.fd, POLLIN, 0};
        if (::poll(&p, 1, 10) <= 0) continue;
        unsigned char in[128];
        sockaddr_in from{};
        socklen_t n = sizeof from;
        const ssize_t got = ::recvfrom(socket.fd, in, sizeof in, 0, reinterpret_cast<sockaddr*>(&from), &n);
        const rt::Decoded d = rt::decode(in, std::size_t(got));
        if (d.status != rt::DecodeStatus::ok) continue;
        const rt::Message& m = d.message;
        rt::Message r;
        r.session_id = m.session_id;
        r.sequence = m.sequence;
        if (m.type == rt::MessageType::hello) {
          ++hellos;
          r.type = rt::MessageType::hello_reply;
          r.sample_time_ns = m.sample_time_ns;
          r.counts_per_rev = counts_per_rev;
          r.voltage_limit_v = 5.0f;
        } else if (m.type == rt::MessageType::sample_request) {
          ++requests;
          r.type = rt::MessageType::sample;
          r.counts = counts;
          r.time_ns = 0;
        } else {
          if (m.type == rt::MessageType::voltage) {
            ++voltages;
            last_voltage_v = m.voltage_v;
            if (m.voltage_v != 0) ++nonzero_voltages;
          }
          if (m.type == rt::MessageType::bye) {
            bye_after_zero = last_voltage_v == 0.0f;
            return;
          }
          continue;
        }
        unsigned char out[rt::kMaxMessageBytes];
        ::sendto(socket.fd, out, rt::encode(r, out), 0, reinterpret_cast<sockaddr*>(&from), n);
      }
    });
  }
  ~FakeBoard() {
    if (thread_.joinable()) thread_.join();
  }
  int port() const {
    sockaddr_in a{};
    socklen_t n = sizeof a;
    ::getsockname(socket.fd, reinterpret_cast<sockaddr*>(&a), &n);
    return ntohs(a.sin_port);
  }
  void join() {
    if (thread_.joinable()) thread_.join();
  }
  Socket socket;
  std::atomic<int> hellos{0}, requests{0}, voltages{0}, nonzero_voltages{0};
  std::atomic<float> last_voltage_v{-1.0f};
  std::atomic<bool> bye_after_zero{false};

 private:
  std::thread thread_;
};

TEST_F(RtTest, ABoardsCountsPerRevBeyondAnIntIsRefusedBeforeAnyVoltage) {
  const fs::path sc = scenario("type = \"pid\"\n");
  for (const std::uint32_t cpr : {2147483648u, 4294967295u, 0u}) {
    FakeBoard board(cpr, 0);
    port_ = board.port();
    EXPECT_EQ(rt(sc, {"--hello-timeout", "1"}), 2) << cpr;
    EXPECT_NE(rt_err().find("counts_per_rev"), std::string::npos) << rt_err();
    EXPECT_GE(board.hellos.load(), 1);
    EXPECT_EQ(board.requests.load(), 0);
    EXPECT_EQ(board.voltages.load(), 0);
    EXPECT_FALSE(fs::exists(out()));
    // Unblock the board's thread: a bye of no session.
    rt::Message bye;
    bye.type = rt::MessageType::bye;
    Socket().send_to(port_, bye);
  }
}

// An encoder stuck at 2^62 counts: |θ_d − θ_m| is far beyond 100 rad at the
// first sample, so rt stops there (0 V, bye, log kept) and exits 3, as `run`.
TEST_F(RtTest, AStuckAbsurdEncoderIsADivergenceStop) {
  const fs::path sc = scenario("type = \"pid\"\n");
  FakeBoard board(2048, std::int64_t(1) << 62);
  port_ = board.port();
  EXPECT_EQ(rt(sc, {"--silent-periods", "200"}), 3) << rt_err();
  board.join();
  EXPECT_NE(rt_err().find("diverged"), std::string::npos) << rt_err();
  const json s = summary();
  EXPECT_EQ(s["stop"]["reason"], "diverged");
  EXPECT_TRUE(s["diverged"]);
  EXPECT_FALSE(s["stop"]["completed"]);
  const std::size_t rows = s["timing"]["samples"];
  EXPECT_GE(rows, 1u);
  EXPECT_LE(rows, 5u);
  EXPECT_TRUE(board.bye_after_zero.load());
  EXPECT_LE(board.nonzero_voltages.load(), 1);  // at most the one of the diverged sample, at once overwritten
  std::ifstream in(out() / "log.csv");
  std::string header, last, line;
  std::getline(in, header);
  while (std::getline(in, line)) last = line;
  EXPECT_EQ(last.substr(last.find(',') + 1, 2), "0,") << last;  // the last row holds 0 V
}

TEST_F(RtTest, AFullDiskStopsAtZeroVoltsAndKeepsTheRowsWritten) {
  const fs::path sc = scenario("type = \"pid\"\n");
  Child m;
  motor(m, sc);
  std::vector<std::string> args = {DCSERVO_CLI, "rt", sc.string(), "--hardware", endpoint(), "--out",
                                   out().string(), "--no-plots", "--silent-periods", "200"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err = (dir_ / "rt.err").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the seam: a file size limit of 64 KiB (EFBIG, as ENOSPC), SIGXFSZ ignored
    const rlimit limit{64 * 1024, 64 * 1024};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    ::signal(SIGXFSZ, SIG_IGN);
    const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    ::execv(DCSERVO_CLI, argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 1) << rt_err();
  EXPECT_EQ(m.wait(), 0);  // it got the bye
  EXPECT_NE(rt_err().find("log.csv"), std::string::npos) << rt_err();
  const json s = summary();
  EXPECT_EQ(s["stop"]["reason"], "log_write_failed");
  const std::size_t rows = s["timing"]["samples"];
  EXPECT_GE(rows, 100u);
  EXPECT_LT(rows, 1500u);
  EXPECT_LE(fs::file_size(out() / "log.csv"), 64u * 1024u);
  check_log(rows, 0.001);  // whole rows only, evenly spaced
  EXPECT_LT(s["stop"]["samples_run"].get<std::size_t>(), 1500u);  // it stopped, not ran to the end
}

TEST_F(RtTest, OffLoopbackAKeyIsRequiredAndAKeyMustBePrivate) {
  const fs::path sc = scenario("type = \"pid\"\n");
  {  // Non-loopback without --key: refused before anything is sent.
    Child c;
    spawn(c, "rt", {"rt", sc.string(), "--hardware", "udp://192.0.2.1:" + std::to_string(port_), "--out",
                    out().string()});
    EXPECT_EQ(c.wait(), 2);
    EXPECT_NE(rt_err().find("not a loopback address"), std::string::npos) << rt_err();
    Child v;
    spawn(v, "motor", {"virtual-motor", sc.string(), "--listen", "udp://0.0.0.0:" + std::to_string(port_)});
    EXPECT_EQ(v.wait(), 2);
    EXPECT_NE(read(v.err).find("not a loopback address"), std::string::npos) << read(v.err);
  }
  const fs::path key = dir_ / "link.key";
  Child g;
  spawn(g, "keygen", {"keygen", key.string()});
  ASSERT_EQ(g.wait(), 0);
  {  // keygen never overwrites.
    const std::string before = read(key);
    Child again;
    spawn(again, "keygen", {"keygen", key.string()});
    EXPECT_EQ(again.wait(), 2);
    EXPECT_EQ(read(key), before);
  }
  {  // A key with a serial endpoint: the serial link is not authenticated, so --key is refused.
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
    ASSERT_GE(master, 0);
    ASSERT_EQ(::grantpt(master), 0);
    ASSERT_EQ(::unlockpt(master), 0);
    Child c;
    spawn(c, "rt", {"rt", sc.string(), "--hardware", std::string("serial://") + ::ptsname(master), "--key",
                    key.string(), "--out", out().string()});
    EXPECT_EQ(c.wait(), 2);
    EXPECT_NE(rt_err().find("--key"), std::string::npos) << rt_err();
    pollfd p{master, POLLIN, 0};
    EXPECT_EQ(::poll(&p, 1, 0), 0);  // nothing was written to the line
    ::close(master);
  }
  ::chmod(key.c_str(), 0640);
  {
    Listener l(port_);
    EXPECT_EQ(rt(sc, {"--key", key.string()}), 2);
    EXPECT_NE(rt_err().find("too open"), std::string::npos) << rt_err();
    EXPECT_FALSE(l.received());
  }
  {
    Child v;
    spawn(v, "motor", {"virtual-motor", sc.string(), "--listen", endpoint(), "--key", key.string()});
    EXPECT_EQ(v.wait(), 2);
    EXPECT_NE(read(v.err).find("too open"), std::string::npos) << read(v.err);
  }
  EXPECT_FALSE(fs::exists(out()));
}

// With one key on both sides the run completes; datagrams tagged with another
// key (even a stranger's hello) are ignored and counted; a host with another
// key gets no answer at all.
TEST_F(RtTest, AuthenticatedRunIgnoresWrongTags) {
  const fs::path sc = scenario("type = \"pid\"\n", 0.5);
  const fs::path key = dir_ / "link.key", other = dir_ / "other.key";
  for (const fs::path& k : {key, other}) {
    Child g;
    spawn(g, "keygen", {"keygen", k.string()});
    ASSERT_EQ(g.wait(), 0);
  }
  rt::AuthKey wrong;
  ASSERT_TRUE(rt::parse_key_hex(read(other).substr(0, 64), wrong));
  {
    Child m;
    motor(m, sc, {"--key", key.string()});
    Attacker attacker(port_, &wrong);
    Child r;
    spawn(r, "rt", {"rt", sc.string(), "--hardware", endpoint(), "--key", key.string(), "--out", out().string(),
                    "--no-plots", "--silent-periods", "200"});
    ASSERT_TRUE(wait_for_text(dir_ / "rt.err", "rt: controller")) << rt_err();
    attacker.start();
    EXPECT_EQ(r.wait(), 0) << rt_err();
    attacker.finish();
    EXPECT_EQ(m.wait(), 0);
    const std::string motor_err = read(m.err);
    EXPECT_GE(motor_stat(motor_err, "bad tag"), attacker.sent.load() / 2) << motor_err;
    EXPECT_LE(motor_stat(motor_err, "bad tag"), attacker.sent.load()) << motor_err;
    EXPECT_GE(attacker.sent.load(), 100);
    EXPECT_EQ(motor_stat(motor_err, "refused hellos"), 0) << motor_err;  // a wrong tag is not even a hello
    EXPECT_FALSE(attacker.socket.received());
    const json s = summary();
    EXPECT_TRUE(s["hardware"]["authenticated"]);
    EXPECT_TRUE(s["stop"]["completed"]);
    check_log(500, 0.001);
  }
  fs::remove_all(out());
  {  // The host with another key: the motor ignores its hellos, rt refuses (exit 2), nothing written.
    Child m;
    motor(m, sc, {"--key", key.string(), "--idle-timeout", "1"});
    EXPECT_EQ(rt(sc, {"--key", other.string(), "--hello-timeout", "0.5"}), 2);
    EXPECT_NE(rt_err().find("no board answered"), std::string::npos) << rt_err();
    EXPECT_EQ(m.wait(), 0);
    EXPECT_GE(motor_stat(read(m.err), "bad tag"), 3) << read(m.err);
    EXPECT_FALSE(fs::exists(out()));
  }
}

TEST_F(RtTest, ASerialPathThatIsNotADeviceIsRefusedAndLeftAlone) {
  const fs::path sc = scenario("type = \"pid\"\n");
  const fs::path file = dir_ / "scratch.txt";
  std::ofstream(file) << "keep me\n";
  const auto before = fs::last_write_time(file);
  fs::create_symlink(file, dir_ / "link");
  fs::create_directory(dir_ / "folder");
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  for (const fs::path& p : {file, dir_ / "link", dir_ / "folder", dir_ / "fifo"}) {
    Child c;
    spawn(c, "rt", {"rt", sc.string(), "--hardware", "serial://" + p.string(), "--out", out().string(),
                    "--hello-timeout", "0.3"});
    EXPECT_EQ(c.wait(), 2) << p;
    EXPECT_NE(rt_err().find("not a serial device"), std::string::npos) << rt_err();
  }
  EXPECT_EQ(read(file), "keep me\n");
  EXPECT_EQ(fs::last_write_time(file), before);
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(RtTest, IdleTimeoutMustBeAFinitePositiveTime) {
  const fs::path sc = scenario("type = \"pid\"\n");
  for (const char* t : {"inf", "nan", "-1", "0"}) {
    Child v;
    spawn(v, "motor", {"virtual-motor", sc.string(), "--listen", endpoint(), "--idle-timeout", t});
    EXPECT_EQ(v.wait(), 2) << t;
    EXPECT_NE(read(v.err).find("--idle-timeout"), std::string::npos) << read(v.err);
  }
  for (const char* t : {"inf", "nan", "-1"}) {
    EXPECT_EQ(rt(sc, {"--hello-timeout", t}), 2) << t;
    EXPECT_NE(rt_err().find("--hello-timeout"), std::string::npos) << rt_err();
  }
}

}  // namespace
