// Real-time safety: no heap allocation during 10⁵ steps of every controller,
// estimator, sensor model, the plant (both integrators) and the whole
// ClosedLoop. Global operator new/delete and malloc/calloc/realloc are
// replaced by counting versions (forwarding to glibc's __libc_* allocator);
// counting is armed only around the stepping loops, assertions run outside.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#include "dcservo/any_sensor.hpp"
#include "dcservo/closed_loop.hpp"
#include "dcservo/controller.hpp"
#include "dcservo/dc_motor.hpp"
#include "dcservo/encoder_sensor.hpp"
#include "dcservo/estimator.hpp"
#include "dcservo/ideal_sensor.hpp"
#include "dcservo/lqr_controller.hpp"
#include "dcservo/pid.hpp"
#include "dcservo/reference.hpp"
#include "dcservo/rls_multi_forgetting.hpp"
#include "dcservo/sliding_mode.hpp"
#include "dcservo/hardware_loop.hpp"
#include "rt/clock.hpp"
#include "rt/protocol.hpp"
#include "rt/udp_hardware.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>
#include <thread>

// Sanitizers own malloc: under ASan/TSan/MSan the hooks are left out and the tests skip.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DCSERVO_NO_ALLOCATION_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define DCSERVO_NO_ALLOCATION_HOOKS 1
#endif
#endif

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};
[[maybe_unused]] void note() noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#ifndef DCSERVO_NO_ALLOCATION_HOOKS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

extern "C" {
void* malloc(std::size_t n) { note(); return __libc_malloc(n); }
void* calloc(std::size_t n, std::size_t m) { note(); return __libc_calloc(n, m); }
void* realloc(void* p, std::size_t n) { note(); return __libc_realloc(p, n); }
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { note(); return __libc_malloc(n ? n : 1); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { note(); return __libc_malloc(n ? n : 1); }
void* operator new(std::size_t n, std::align_val_t a) {
  note();
  if (void* p = std::aligned_alloc(std::size_t(a), (n + std::size_t(a) - 1) / std::size_t(a) * std::size_t(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#endif  // DCSERVO_NO_ALLOCATION_HOOKS

namespace dcservo {
namespace {

constexpr int kSteps = 100000;

/// Counts allocations made by `body`.
#ifdef DCSERVO_NO_ALLOCATION_HOOKS
#define DCSERVO_REQUIRE_HOOKS() GTEST_SKIP() << "allocation hooks are disabled under sanitizers"
#else
#define DCSERVO_REQUIRE_HOOKS() (void)0
#endif

template <typename Body>
long allocations_during(Body&& body) {
  g_allocations = 0;
  g_armed = true;
  body();
  g_armed = false;
  return g_allocations.load();
}

TEST(Allocation, CountingHookSeesAllocations) {
  DCSERVO_REQUIRE_HOOKS();
  // The hook itself works: a vector growth and a malloc are counted.
  const long n = allocations_during([] {
    std::vector<int> v;
    v.push_back(1);
    void* p = std::malloc(16);
    std::free(p);
    asm volatile("" ::: "memory");
  });
  EXPECT_GE(n, 2);
}

template <typename Scalar>
ControlInput<Scalar> input_at(int k, Scalar v_prev, const MotorState<Scalar>& x) {
  const auto ref = paper_sine<Scalar>().evaluate(Scalar(k * 1e-3));
  return {{x.angle_rad, x.velocity_rad_per_s}, ref, v_prev, Scalar(1e-3)};
}

template <typename Scalar>
void controllers_and_estimators() {
  PidController<Scalar> pid;
  LqrParameters<Scalar> lp;
  lp.gain = {Scalar(-31.6), Scalar(-0.99)};
  lp.nominal_a_per_s = Scalar(45);
  lp.nominal_b = Scalar(1074);
  LqrController<Scalar> lqr(lp);
  SlidingModeParameters<Scalar> fixed;
  fixed.mode = SwitchingGainMode::fixed;
  SlidingModeController<Scalar> smc_fixed(fixed), smc_adaptive{SlidingModeParameters<Scalar>{}};
  AnyController<Scalar> any(smc_adaptive);
  RlsMultiForgetting<Scalar> rls{RlsParameters<Scalar>{}};
  Estimator<Scalar> estimator{EstimatorParameters<Scalar>{}};
  // the robust estimator with every optional part on (load filter, guard, restart), alone and in an SMC
  EstimatorParameters<Scalar> rp;
  rp.method = EstimatorMethod::robust;
  rp.robust.load_filter_bandwidth_rad_per_s = Scalar(50);
  rp.robust.load_step_threshold = Scalar(4);
  rp.robust.restart_filters_on_change = true;
  Estimator<Scalar> robust{rp};
  SlidingModeParameters<Scalar> sp;
  sp.estimator = rp;
  SlidingModeController<Scalar> smc_robust(sp);
  DcMotor<Scalar> motor(qube_servo_2<Scalar>(), 1, Integrator::exact_zoh);
  motor.prepare(double(Scalar(1e-3)));
  Scalar v = 0, sink = 0;
  const long n = allocations_during([&] {
    for (int k = 0; k < kSteps; ++k) {
      const auto in = input_at<Scalar>(k, v, motor.state());
      sink += pid.update(in) + lqr.update(in) + smc_fixed.update(in) + any.update(in);
      v = limit_voltage(smc_adaptive.update(in), Scalar(5)).voltage_v;
      (void)rls.update(in.measurement.velocity_rad_per_s, v, Scalar(1e-3));
      estimator.update(in.measurement, v, Scalar(1e-3));
      robust.update(in.measurement, v, Scalar(1e-3));
      sink += smc_robust.update(in);
      motor.step(v, Scalar(1e-3));
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_GT(robust.robust()->counters().updates, 0u);  // the robust estimator did run
  EXPECT_GT(smc_robust.estimator().robust()->counters().updates, 0u);
}
TEST(Allocation, ControllersAndEstimatorsDouble) { DCSERVO_REQUIRE_HOOKS(); controllers_and_estimators<double>(); }
TEST(Allocation, ControllersAndEstimatorsFloat) { DCSERVO_REQUIRE_HOOKS(); controllers_and_estimators<float>(); }

template <typename Scalar>
void sensors_and_plant() {
  IdealSensor<Scalar> ideal;
  EncoderParameters<Scalar> ep;
  ep.noise_std_rad = Scalar(1e-3);
  EncoderSensor<Scalar> encoder(ep);
  AnySensor<Scalar> any(encoder);
  auto coulomb = qube_servo_2<Scalar>(Attachment::disk);
  coulomb.coulomb_friction_nm = Scalar(1e-3);
  DcMotor<Scalar> rk4(qube_servo_2<Scalar>(), 10, Integrator::rk4);
  DcMotor<Scalar> zoh(qube_servo_2<Scalar>(), 10, Integrator::exact_zoh);
  DcMotor<Scalar> fallback(coulomb, 10, Integrator::exact_zoh);
  Scalar sink = 0;
  const long n = allocations_during([&] {
    for (int k = 0; k < kSteps; ++k) {
      const Scalar v = Scalar((k / 500) % 2 ? 3 : -3);
      // A parameter change (schedule) every 10⁴ steps: recomputes the ZOH coefficients.
      if (k % 10000 == 5000) zoh.set_parameters(qube_servo_2<Scalar>(k % 20000 ? Attachment::disk : Attachment::none));
      rk4.step(v, Scalar(1e-3));
      zoh.step(v, Scalar(1e-3));
      fallback.step(v, Scalar(1e-3));
      sink += ideal.sample(rk4.state(), Scalar(1e-3)).velocity_rad_per_s +
              encoder.sample(zoh.state(), Scalar(1e-3)).velocity_rad_per_s +
              any.sample(fallback.state(), Scalar(1e-3)).angle_rad;
    }
  });
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(zoh.uses_exact_zoh());
  EXPECT_TRUE(std::isfinite(sink));
}
TEST(Allocation, SensorsAndPlantDouble) { DCSERVO_REQUIRE_HOOKS(); sensors_and_plant<double>(); }
TEST(Allocation, SensorsAndPlantFloat) { DCSERVO_REQUIRE_HOOKS(); sensors_and_plant<float>(); }

template <typename Scalar>
void whole_closed_loop() {
  LoopSettings<Scalar> s;
  s.duration_s = 100.0;  // 10⁵ samples
  s.motor = qube_servo_2<Scalar>(Attachment::disk);
  const std::vector<PlantChange<Scalar>> schedule{{30.0, qube_servo_2<Scalar>(Attachment::none)},
                                                  {60.0, qube_servo_2<Scalar>(Attachment::disk)}};
  for (int c = 0; c < 3; ++c) {
    AnyController<Scalar> controller = c == 0 ? AnyController<Scalar>(SlidingModeController<Scalar>(SlidingModeParameters<Scalar>{}))
                                       : c == 1 ? AnyController<Scalar>(PidController<Scalar>())
                                                : AnyController<Scalar>(LqrController<Scalar>());
    AnySensor<Scalar> sensor = c == 0 ? AnySensor<Scalar>(EncoderSensor<Scalar>()) : AnySensor<Scalar>(IdealSensor<Scalar>());
    ClosedLoop<Scalar> loop(s, sensor, paper_sine<Scalar>(), controller, schedule);
    Figures f;
    const long n = allocations_during([&] { f = loop.run(); });
    EXPECT_EQ(n, 0) << "controller " << c;
    EXPECT_EQ(f.samples, 100000u);
  }
}
TEST(Allocation, WholeClosedLoopDouble) { DCSERVO_REQUIRE_HOOKS(); whole_closed_loop<double>(); }
TEST(Allocation, WholeClosedLoopFloat) { DCSERVO_REQUIRE_HOOKS(); whole_closed_loop<float>(); }

// The periodic path of `dcservo rt`: HardwareLoop over the UDP link (send,
// ppoll, recv) with every controller. A board socket in this thread puts
// each sample's answer in the link's receive buffer before the request.
TEST(Allocation, HardwareLoopOverUdp) {
  DCSERVO_REQUIRE_HOOKS();
  const int board = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  ASSERT_EQ(::bind(board, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  ::getsockname(board, reinterpret_cast<sockaddr*>(&a), &len);
  rt::Endpoint e;
  e.text = "udp://127.0.0.1";
  e.host = "127.0.0.1";
  e.port = ntohs(a.sin_port);
  rt::UdpHardware link(e);
  sockaddr_in host{};
  std::uint64_t session = 0;
  std::thread hello([&] {  // answer the handshake, learn the link's address
    unsigned char in[128], out[rt::kMaxMessageBytes];
    socklen_t n = sizeof host;
    const ssize_t got = ::recvfrom(board, in, sizeof in, 0, reinterpret_cast<sockaddr*>(&host), &n);
    session = rt::decode(in, std::size_t(got)).message.session_id;  // the reply carries the host's session
    rt::Message r;
    r.session_id = session;
    r.type = rt::MessageType::hello_reply;
    r.sample_time_ns = 1'000'000;
    r.counts_per_rev = 2048;
    r.voltage_limit_v = 5;
    ::sendto(board, out, rt::encode(r, out), 0, reinterpret_cast<sockaddr*>(&host), sizeof host);
  });
  (void)link.hello(1'000'000, 2.0);
  hello.join();
  for (int c = 0; c < 3; ++c) {
    AnyController<double> controller = c == 0 ? AnyController<double>(SlidingModeController<double>(SlidingModeParameters<double>{}))
                                       : c == 1 ? AnyController<double>(PidController<double>())
                                                : AnyController<double>(LqrController<double>());
    HardwareLoop<double, AnyController<double>> loop(HardwareLoopSettings<double>{}, paper_sine<double>(), controller);
    DcMotor<double> motor(qube_servo_2<double>(), 1, Integrator::exact_zoh);
    motor.prepare(1e-3);
    std::uint32_t sequence = std::uint32_t(link.counters().requests);
    int answered = 0;
    const long n = allocations_during([&] {
      unsigned char out[rt::kMaxMessageBytes], in[128];
      for (int k = 0; k < 2000; ++k) {
        rt::Message m;
        m.type = rt::MessageType::sample;
        m.session_id = session;
        m.sequence = ++sequence;
        m.counts = std::int64_t(std::floor(motor.state().angle_rad / (6.283185307179586 / 2048)));
        ::sendto(board, out, rt::encode(m, out), 0, reinterpret_cast<sockaddr*>(&host), sizeof host);
        const HardwareSample<double> s = loop.step(link, rt::now_ns() + 100'000'000);
        answered += s.reading.status == HardwareStatus::ok;
        while (::recv(board, in, sizeof in, MSG_DONTWAIT) > 0) {}  // the request and the voltage
        motor.step(s.voltage_v, 1e-3);
      }
    });
    EXPECT_EQ(n, 0) << "controller " << c;
    EXPECT_EQ(answered, 2000) << "controller " << c;
  }
  ::close(board);
}

}  // namespace
}  // namespace dcservo
