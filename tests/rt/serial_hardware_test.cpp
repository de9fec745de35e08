// Tests of src/rt/serial_hardware.hpp against a fake board on a
// pseudo-terminal (posix_openpt): the handshake of docs/hardware.md "Serial
// protocol" version 2 (and its refusals), the session id on every line,
// encoder lines with comments, garbage and another session's answers between
// them, voltage lines in millivolts, the timeout of a silent board,
// and a closed loop (HardwareLoop, PID on a sine) through the line against a
// board that steps the DC motor model on every voltage line.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "dcservo/dc_motor.hpp"
#include "dcservo/hardware_loop.hpp"
#include "dcservo/os/config_error.hpp"
#include "dcservo/motor_parameters.hpp"
#include "dcservo/pid.hpp"
#include "rt/clock.hpp"
#include "rt/serial_hardware.hpp"

namespace {

using namespace dcservo;

/// The master side of a pty, speaking the board's side of the line protocol.
class FakeBoard {
 public:
  /// hello_reply: the board's H line, "{s}" standing for the host's session.
  explicit FakeBoard(std::string hello_reply = "H 2 {s} 1000 2048 5000") : hello_(std::move(hello_reply)) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    grantpt(master_);
    unlockpt(master_);
    path_ = ptsname(master_);
  }
  ~FakeBoard() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    ::close(master_);
  }
  void start() { thread_ = std::thread([this] { serve(); }); }
  [[nodiscard]] rt::Endpoint endpoint() const {
    rt::Endpoint e;
    e.kind = rt::Endpoint::Kind::serial;
    e.text = "serial://" + path_;
    e.device = path_;
    e.baud = 115200;
    return e;
  }
  long silent_after = -1;  // sample lines answered before going silent
  bool with_motor = false;
  std::vector<std::string> received;  // every host line
  std::string session;                // the host's session id, from its hello
  std::atomic<bool> bye{false};

 private:
  void say(const std::string& line) {
    const std::string s = line + "\n";
    (void)::write(master_, s.data(), s.size());
  }
  void serve() {
    DcMotor<double> motor(qube_servo_2<double>(Attachment::none), 10, Integrator::exact_zoh);
    const double count_rad = 6.283185307179586 / 2048;
    std::string pending;
    long samples = 0;
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 10) <= 0) continue;
      char buffer[256];
      const ssize_t n = ::read(master_, buffer, sizeof buffer);
      if (n <= 0) continue;
      pending.append(buffer, std::size_t(n));
      for (auto nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
        const std::string line = pending.substr(0, nl);
        pending.erase(0, nl + 1);
        received.push_back(line);
        if (line[0] == 'H') {
          session = line.size() > 20 ? line.substr(4, 16) : "";
          std::string reply = hello_;
          if (const auto at = reply.find("{s}"); at != std::string::npos) reply.replace(at, 3, session);
          say("# fake board v0");
          say(reply);
        } else if (line[0] == 'S') {
          ++samples;
          if (silent_after >= 0 && samples > silent_after) continue;
          const long long counts =
              with_motor ? (long long)std::floor(motor.state().angle_rad / count_rad) : 10 * samples;
          const std::string rest = line.substr(19);  // after "S <session> "
          say("noise that does not parse");
          say("E 00000000000000ff " + rest + " 999 0 0");  // another session's answer
          say("E " + session + " " + rest + " " + std::to_string(counts) + " " + std::to_string(samples * 1000) + " 0");
        } else if (line[0] == 'V' && with_motor) {
          char sess[20];
          unsigned long seq = 0;
          long mv = 0;
          std::sscanf(line.c_str(), "V %19s %lu %ld", sess, &seq, &mv);
          motor.step(double(mv) * 1e-3, 1e-3);
        } else if (line[0] == 'B') {
          bye = true;
        }
      }
    }
  }
  int master_ = -1;
  std::string path_, hello_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

std::int64_t in_ms(int ms) { return rt::now_ns() + std::int64_t(ms) * 1'000'000; }

TEST(SerialHardware, HandshakeSamplesVoltagesAndBye) {
  FakeBoard board;
  rt::SerialHardware hw(board.endpoint());
  board.start();
  const rt::BoardInfo info = hw.hello(1'000'000, 2.0);
  EXPECT_EQ(info.counts_per_rev, 2048);
  EXPECT_DOUBLE_EQ(info.voltage_limit_v, 5.0);
  for (int k = 1; k <= 3; ++k) {
    const EncoderReading r = hw.read_encoder(in_ms(500));
    ASSERT_EQ(r.status, HardwareStatus::ok);
    EXPECT_EQ(r.counts, 10 * k);
    EXPECT_EQ(r.time_ns, std::int64_t(k) * 1'000'000);
    EXPECT_EQ(hw.write_voltage(-1.2345), HardwareStatus::ok);
  }
  hw.bye();
  for (int n = 0; n < 200 && !board.bye; ++n) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(board.bye);
  const std::string& id = board.session;
  ASSERT_EQ(id.size(), 16u);
  EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos) << id;
  EXPECT_NE(id, "0000000000000000");
  const std::vector<std::string> expected = {"H 2 " + id + " 1000", "S " + id + " 1", "V " + id + " 1 -1235",
                                             "S " + id + " 2",      "V " + id + " 2 -1235", "S " + id + " 3",
                                             "V " + id + " 3 -1235", "V " + id + " 3 0",    "B " + id};
  EXPECT_EQ(board.received, expected);
  EXPECT_EQ(hw.counters().answers, 3u);
  EXPECT_EQ(hw.counters().ignored, 7u);  // the comment, three unparsable lines, three of another session
}

TEST(SerialHardware, EveryHelloPicksANewSession) {
  std::vector<std::string> ids;
  for (int n = 0; n < 3; ++n) {
    FakeBoard board;
    rt::SerialHardware hw(board.endpoint());
    board.start();
    (void)hw.hello(1'000'000, 2.0);
    ids.push_back(board.session);
  }
  EXPECT_NE(ids[0], ids[1]);
  EXPECT_NE(ids[1], ids[2]);
}

TEST(SerialHardware, AnswerToAnotherSessionIsNotAHello) {
  FakeBoard board("H 2 00000000000000ff 1000 2048 5000");
  rt::SerialHardware hw(board.endpoint());
  board.start();
  EXPECT_THROW((void)hw.hello(1'000'000, 0.5), io::ConfigError);
  EXPECT_GE(hw.counters().ignored, 1u);
}

TEST(SerialHardware, SilentBoardTimesOut) {
  FakeBoard board;
  board.silent_after = 1;
  rt::SerialHardware hw(board.endpoint());
  board.start();
  (void)hw.hello(1'000'000, 2.0);
  EXPECT_EQ(hw.read_encoder(in_ms(500)).status, HardwareStatus::ok);
  const std::int64_t t0 = rt::now_ns();
  EXPECT_EQ(hw.read_encoder(t0 + 20'000'000).status, HardwareStatus::no_answer);
  EXPECT_GE(rt::now_ns(), t0 + 20'000'000);
  EXPECT_EQ(hw.counters().lost, 1u);
}

TEST(SerialHardware, RefusesAnotherVersionOrSampleTime) {
  for (const char* reply : {"H 1 1000 2048 5000", "H 3 {s} 1000 2048 5000", "H 2 {s} 2000 2048 5000",
                            "H 2 {s} 1000 0 5000"}) {
    FakeBoard board(reply);
    rt::SerialHardware hw(board.endpoint());
    board.start();
    EXPECT_THROW((void)hw.hello(1'000'000, 1.0), io::ConfigError) << reply;
  }
}

TEST(SerialHardware, MissingDeviceIsRefused) {
  rt::Endpoint e;
  e.kind = rt::Endpoint::Kind::serial;
  e.text = "serial:///dev/no-such-tty";
  e.device = "/dev/no-such-tty";
  EXPECT_THROW(rt::SerialHardware hw(e), io::ConfigError);
}

TEST(SerialHardware, ClosedLoopThroughTheLineTracksTheSine) {
  FakeBoard board;
  board.with_motor = true;
  rt::SerialHardware hw(board.endpoint());
  board.start();
  const rt::BoardInfo info = hw.hello(1'000'000, 2.0);
  HardwareLoopSettings<double> s;
  s.counts_per_rev = info.counts_per_rev;
  s.voltage_limit_v = info.voltage_limit_v;
  Reference<double> ref;
  ReferenceComponent<double> sine;
  sine.type = ReferenceKind::sine;
  sine.amplitude_rad = 1.5707963267948966;
  sine.frequency_hz = 0.5;
  ref.add(sine);
  HardwareLoop<double, PidController<double>> loop(s, ref, PidController<double>());
  double sum_sq = 0;
  const int n = 600;
  for (int k = 0; k < n; ++k) {
    const HardwareSample<double> r = loop.step(hw, in_ms(500));
    ASSERT_EQ(r.reading.status, HardwareStatus::ok) << k;
    sum_sq += std::pow(r.reference.angle_rad - r.measured.angle_rad, 2);
  }
  EXPECT_LT(std::sqrt(sum_sq / n) * 57.29577951308232, 3.0);  // PID on the simulated sine: ≈ 1.4°
}

}  // namespace
