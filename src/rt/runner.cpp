#include "rt/runner.hpp"

#include "dcservo/os/did_you_mean.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/os/safe_text.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <optional>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "dcservo/divergence.hpp"
#include "dcservo/hardware_loop.hpp"
#include "rt/auth_key.hpp"
#include "rt/refusal.hpp"
#include "dcservo/scenario/log_constants.hpp"
#include "dcservo/paper/paper.hpp"
#include "dcservo/os/process.hpp"
#include "dcservo/run/results_writer.hpp"
#include "dcservo/scenario/scenario.hpp"
#include "dcservo/run/simulation.hpp"
#include "dcservo/metrics.hpp"
#include "rt/clock.hpp"
#include "rt/link.hpp"
#include "rt/log_columns.hpp"
#include "rt/protocol.hpp"
#include "rt/realtime.hpp"
#include "rt/ring_buffer.hpp"

namespace dcservo::rt {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Loop = HardwareLoop<double, AnyController<double>>;

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig, std::memory_order_relaxed); }

/// One row of log.csv: a HardwareLoop sample and when it ran.
struct Row {
  HardwareSample<double> sample;
  std::int64_t wake_ns = 0;     // when the period's sleep ended
  std::int64_t deadline_ns = 0; // t₀ + k·Ts
  std::int64_t done_ns = 0;     // when read, compute and write were done
};

/// Median cost of one controller update [ns] over n updates on a sine input.
double measure_step_cost_ns(AnyController<double> c, const Reference<double>& ref, double ts, int n) {
  std::vector<std::int64_t> cost(static_cast<std::size_t>(n));
  double v = 0;
  for (int k = 0; k < n; ++k) {
    const ReferenceSample<double> r = ref.evaluate(double(k) * ts);
    const Measurement<double> m{r.angle_rad * 0.99, r.velocity_rad_per_s * 0.99};
    const std::int64_t t0 = now_ns();
    v = limit_voltage(c.update({m, r, v, ts}), 5.0).voltage_v;
    cost[std::size_t(k)] = now_ns() - t0;
  }
  std::nth_element(cost.begin(), cost.begin() + n / 2, cost.end());
  return double(cost[std::size_t(n / 2)]);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * double(v.size() - 1);
  const std::size_t lo = std::size_t(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

/// Drains the ring into log.csv and the figures; runs on its own thread.
/// Every write is checked: at the first that fails the file is cut back to
/// the rows written whole, failed() turns true (the periodic loop stops) and
/// later rows are not written; finish() checks the sync and the close too.
class LogWriter {
 public:
  /// Eq. 40 with the nominal plant's R and k_m (docs/model.md §9).
  LogWriter(const fs::path& file, std::uint64_t samples, double ts, const MotorParameters<double>& nominal)
      : ring_(16384), metrics_(samples, nominal.resistance_ohm, nominal.backemf_constant_v_s_per_rad), ts_(ts) {
    fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) throw std::runtime_error("cannot write " + file.string() + ": " + std::strerror(errno));
    const std::string header = log_header();
    if (!write_all(header.data(), header.size())) {
      const int e = errno;
      ::close(fd_);
      throw std::runtime_error("cannot write " + file.string() + ": " + std::strerror(e));
    }
    offset_ = header.size();
    period_us_.reserve(std::size_t(samples));
    latency_us_.reserve(std::size_t(samples));
    thread_ = std::thread([this] { loop(); });
  }
  ~LogWriter() { (void)finish(); }
  bool push(const Row& r) noexcept { return ring_.push(r); }
  /// Joins the writer, syncs and closes log.csv; false when any write, the sync or the close failed.
  bool finish() {
    if (thread_.joinable()) {
      done_.store(true, std::memory_order_release);
      thread_.join();
      if (!failed_.load(std::memory_order_relaxed) && ::fdatasync(fd_) != 0) fail(errno);
      if (::close(fd_) != 0 && !failed_.load(std::memory_order_relaxed)) fail(errno);
      fd_ = -1;
    }
    return !failed_.load(std::memory_order_acquire);
  }
  /// A write failed (read by the periodic thread each period).
  [[nodiscard]] bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }
  /// strerror of the failed write (after failed()).
  [[nodiscard]] std::string error() const { return std::strerror(error_); }
  [[nodiscard]] Figures figures() const { return metrics_.figures(); }
  std::vector<double> period_us_, latency_us_;
  std::uint64_t rows = 0;       // rows in log.csv, whole
  std::uint64_t unwritten = 0;  // rows that reached the writer after a failed write

 private:
  void loop() {
    Row r;
    for (;;) {
      const bool last = done_.load(std::memory_order_acquire);
      while (ring_.pop(r)) write(r);
      if (last) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  bool write_all(const char* data, std::size_t n) noexcept {
    while (n > 0) {
      const ssize_t w = ::write(fd_, data, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        if (w == 0) errno = EIO;
        return false;
      }
      data += w;
      n -= std::size_t(w);
    }
    return true;
  }
  void fail(int error) noexcept {
    error_ = error;
    failed_.store(true, std::memory_order_release);
  }
  void write(const Row& r) {
    if (failed_.load(std::memory_order_relaxed)) {
      ++unwritten;
      return;
    }
    const auto& s = r.sample;
    const double latency_us = double(r.wake_ns - r.deadline_ns) * 1e-3;
    const double period_us = rows > 0 ? double(r.wake_ns - previous_wake_ns_) * 1e-3 : ts_ * 1e6;
    const bool answered = s.reading.status == HardwareStatus::ok;
    LogValues v;
    v.t_s = s.time_s;
    v.voltage_v = s.voltage_v;
    v.encoder_counts = last_counts(s);
    v.angle_rad = s.measured.angle_rad;
    v.omega_meas_rad_per_s = s.measured.velocity_rad_per_s;
    v.theta_ref_rad = s.reference.angle_rad;
    v.omega_ref_rad_per_s = s.reference.velocity_rad_per_s;
    v.error_rad = s.reference.angle_rad - s.measured.angle_rad;
    v.voltage_cmd_v = s.command_v;
    v.sigma = s.signals.sigma;
    v.rho = s.signals.rho;
    v.a_hat_per_s = s.signals.a_hat_per_s;
    v.b_hat = s.signals.b_hat;
    v.hw_time_s = answered ? double(s.reading.time_ns) * 1e-9 : NAN;
    v.wake_latency_us = latency_us;
    v.period_us = period_us;
    v.work_us = double(r.done_ns - r.wake_ns) * 1e-3;
    v.link_status = int(s.reading.status);
    v.hw_faults = s.reading.faults;
    v.faults = s.faults;
    char line[1024];
    const int n = format_log_row(v, line, sizeof line);
    if (n < 0 || !write_all(line, std::size_t(n))) {
      const int e = n < 0 ? EOVERFLOW : errno;
      // Keep only whole rows: cut a partly written one off (shrinking a file needs no space).
      (void)::ftruncate(fd_, off_t(offset_));
      fail(e);
      ++unwritten;
      return;
    }
    offset_ += std::size_t(n);
    previous_wake_ns_ = r.wake_ns;
    if (rows > 0) period_us_.push_back(period_us);
    latency_us_.push_back(latency_us);
    SampleRecord<double> m{};
    m.theta_ref_rad = s.reference.angle_rad;
    m.theta_rad = s.measured.angle_rad;
    m.omega_meas_rad_per_s = s.measured.velocity_rad_per_s;
    m.voltage_v = s.voltage_v;
    m.a_hat_per_s = s.signals.a_hat_per_s;
    m.b_hat = s.signals.b_hat;
    m.a_true_per_s = m.b_true = NAN;
    m.faults = s.faults | (s.reading.faults != 0 || !answered ? 1u << 31 : 0u);
    metrics_.add(m, s.saturated, ts_);
    ++rows;
  }
  std::int64_t last_counts(const HardwareSample<double>& s) {
    if (s.reading.status == HardwareStatus::ok) counts_ = s.reading.counts;
    return counts_;
  }
  SpscRing<Row> ring_;
  MetricsAccumulator metrics_;
  double ts_;
  int fd_ = -1;
  std::size_t offset_ = 0;  // bytes of whole rows in log.csv
  int error_ = 0;
  std::atomic<bool> failed_{false};
  std::thread thread_;
  std::atomic<bool> done_{false};
  std::int64_t previous_wake_ns_ = 0, counts_ = 0;
};

const char* status_name(LoopStop s) {
  switch (s) {
    case LoopStop::hardware_silent: return "hardware_silent";
    case LoopStop::hardware_fault: return "hardware_fault";
    case LoopStop::running: break;
  }
  return "completed";
}

/// Refuses options that make the run impossible: counts below one period, an answer timeout
/// outside (0, 1) periods.
void refuse_bad_options(const RtOptions& o) {
  if (o.silent_periods < 1 || o.fault_periods < 1 || o.lag_periods < 1)
    throw refusal("--silent-periods, --fault-periods and --lag-periods must be ≥ 1");
  if (!(o.answer_timeout > 0 && o.answer_timeout < 1))
    throw refusal("--answer-timeout " + std::to_string(o.answer_timeout) +
                          ": allowed range (0, 1) periods");
  if (!(o.hello_timeout > 0 && o.hello_timeout <= 3600))
    throw refusal("--hello-timeout " + std::to_string(o.hello_timeout) + ": allowed range (0, 3600] s");
}

/// The key for --key, or none; refuses a non-loopback UDP address without one.
std::optional<AuthKey> link_key(const RtOptions& o, const Endpoint& endpoint) {
  std::optional<AuthKey> key;
  if (!o.key_file.empty()) key = read_key_file(o.key_file, "--key");
  if (!key && endpoint.kind == Endpoint::Kind::udp && !is_loopback(endpoint))
    throw refusal("--hardware '" + o.hardware + "': not a loopback address, and the link is not authenticated "
                  "without --key (give --key FILE, the board's key; docs/hardware.md \"Keys\")");
  return key;
}

/// The median step cost [ns] of the scenario's first controller; refused when it exceeds one period.
double refuse_slow_controller(const io::Scenario& sc, const AnyController<double>& controller, std::int64_t ts_ns) {
  const io::ControllerSpec& spec = sc.controllers.front();
  const double cost_ns = measure_step_cost_ns(controller, sc.reference, sc.sample_time_s, 2000);
  if (cost_ns > double(ts_ns))
    throw refusal(sc.source + ": controller '" + spec.name + "' (" + std::string(io::to_string(spec.type())) +
                          ") costs " + std::to_string(cost_ns * 1e-3) + " µs per step (median of 2000), more than " +
                          "sample_time_s = " + std::to_string(sc.sample_time_s * 1e6) +
                          " µs: it cannot run in real time here");
  return cost_ns;
}

HardwareLoopSettings<double> loop_settings(const io::Scenario& sc, const BoardInfo& board, const RtOptions& o) {
  HardwareLoopSettings<double> settings;
  settings.sample_time_s = sc.sample_time_s;
  settings.counts_per_rev = board.counts_per_rev;
  settings.velocity_cutoff_rad_per_s = sc.sensor.encoder.velocity_cutoff_rad_per_s;
  settings.voltage_limit_v = std::min(sc.motor.voltage_limit_v, board.voltage_limit_v);
  settings.silent_samples_max = o.silent_periods;
  settings.fault_samples_max = o.fault_periods;
  return settings;
}

/// One line on what runs in place of what the scenario says: its first
/// controller only, and the board's encoder instead of its [sensor].
void announce(const io::Scenario& sc, const BoardInfo& board, const HardwareLoopSettings<double>& settings) {
  const io::ControllerSpec& spec = sc.controllers.front();
  std::cerr << "rt: controller '" << io::safe_text(spec.name) << "' (" << io::to_string(spec.type()) << ")";
  if (sc.controllers.size() > 1)
    std::cerr << ", the first of the scenario's " << sc.controllers.size() << " (the others do not run)";
  std::cerr << "; the board's encoder, " << board.counts_per_rev << " counts per output rev";
  if (sc.sensor.model != io::SensorModel::encoder || sc.counts_per_output_rev() != board.counts_per_rev)
    std::cerr << " (the scenario's [sensor]: " << io::to_string(sc.sensor.model)
              << (sc.sensor.model == io::SensorModel::encoder ? ", " + std::to_string(sc.counts_per_output_rev()) + " counts per output rev" : std::string())
              << ")";
  std::cerr << ", velocity filter " << settings.velocity_cutoff_rad_per_s << " rad/s; V_max " << settings.voltage_limit_v << " V";
  if (settings.voltage_limit_v < sc.motor.voltage_limit_v)
    std::cerr << " (the board's; the scenario's " << sc.motor.voltage_limit_v << " V)";
  std::vector<std::string> unused;
  if (sc.sensor.encoder.noise_std_rad > 0) unused.emplace_back("noise_std_rad");
  if (sc.sensor.jitter_s > 0) unused.emplace_back("jitter_s");
  if (!sc.sensor.faults.empty()) unused.emplace_back("[[sensor.fault]]");
  for (std::size_t n = 0; n < unused.size(); ++n) std::cerr << (n == 0 ? "; the host does not apply the scenario's " : ", ") << unused[n];
  std::cerr << "\n";
}

/// A few reads at the period (no voltage written, not logged), so that the first samples of the run
/// do not pay for cold caches and page faults.
void warm_up(Link& link, std::int64_t ts_ns, const RtOptions& o) {
  for (int n = 0; n < 20; ++n) {
    const std::int64_t t = now_ns();
    if (o.lockstep) {
      (void)link.read_encoder(t + std::int64_t(o.hello_timeout * 1e9));
      continue;
    }
    (void)link.read_encoder(t + ts_ns);
    sleep_until_ns(t + ts_ns);
  }
}

/// SIGINT and SIGTERM set g_signal while this lives; the previous handlers come back with release().
class StopSignals {
 public:
  StopSignals() {
    struct sigaction action{};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    g_signal.store(0);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
    // A file size limit (RLIMIT_FSIZE) fails the write (EFBIG) like a full disk, instead of killing the
    // process before it commands 0 V.
    struct sigaction ignore{};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    sigaction(SIGXFSZ, &ignore, &old_xfsz_);
  }
  void release() {
    if (released_) return;
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
    sigaction(SIGXFSZ, &old_xfsz_, nullptr);
    released_ = true;
  }
  ~StopSignals() { release(); }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_{}, old_term_{}, old_xfsz_{};
  bool released_ = false;
};

/// What the periodic part did.
struct PeriodicRun {
  std::uint64_t samples_run = 0, overruns = 0, log_dropped = 0;
  std::int64_t last_answer_ns = 0;
  // completed | lag | hardware_silent | hardware_fault | SIGINT | SIGTERM | diverged | log_write_failed
  std::string reason = "completed";
  std::string diverged_why;  // what diverged, in words
  double diverged_at_s = 0;
};

/// Counts whose angle a double no longer holds exactly (|counts| > 2^53).
constexpr std::int64_t kMaxExactCounts = std::int64_t(1) << 53;

/// Whether an answered sample diverged, by `run`'s rule (divergence.hpp) on the measured state, or
/// with counts beyond ±2^53; what diverged in words, or "".
std::string divergence_of(const HardwareSample<double>& s) {
  if (s.reading.counts > kMaxExactCounts || s.reading.counts < -kMaxExactCounts)
    return "the encoder reported " + std::to_string(s.reading.counts) + " counts, beyond ±2^53";
  SampleRecord<double> r{};
  r.theta_ref_rad = s.reference.angle_rad;
  r.theta_rad = s.measured.angle_rad;
  const MotorState<double> measured{s.measured.angle_rad, s.measured.velocity_rad_per_s, 0.0};
  switch (divergence(r, measured)) {
    case Divergence::non_finite: return "the measured state is not finite";
    case Divergence::error_bound:
      return "the tracking error |θ_d − θ_m| = " + std::to_string(std::abs(r.theta_ref_rad - r.theta_rad)) +
             " rad exceeds " + std::to_string(int(kDivergedErrorRad)) + " rad";
    case Divergence::none: break;
  }
  return "";
}

/// The periodic part (no allocation, no file I/O): one loop step per period from t₀ = now + 2 Ts until
/// `samples`, a signal, a lag of more than --lag-periods, or the loop's own stop.
PeriodicRun run_periodic(Loop& loop, Link& link, LogWriter& writer, const RtOptions& o, std::int64_t ts_ns,
                         std::uint64_t samples) {
  PeriodicRun run;
  const std::int64_t t0 = now_ns() + 2 * ts_ns;
  const auto timeout_ns = std::int64_t(o.answer_timeout * double(ts_ns));
  std::uint64_t k = 0;
  int signal = 0;
  const auto lockstep_timeout_ns = std::int64_t(o.hello_timeout * 1e9);
  std::int64_t lockstep_clock = t0;  // lockstep: deadline = wake-up, so latency is 0 and period_us the real one
  for (; k < samples; ++k) {
    std::int64_t deadline = t0 + std::int64_t(k) * ts_ns;
    if (o.lockstep) deadline = lockstep_clock = std::max(lockstep_clock, now_ns());
    else sleep_until_ns(deadline, [] { return g_signal.load(std::memory_order_relaxed) != 0; });
    if ((signal = g_signal.load(std::memory_order_relaxed)) != 0) break;
    const std::int64_t wake = now_ns();
    if (!o.lockstep && wake - deadline > std::int64_t(o.lag_periods) * ts_ns) {
      run.reason = "lag";
      break;
    }
    if (writer.failed()) {
      run.reason = "log_write_failed";
      break;
    }
    Row row;
    row.sample = loop.step(link, o.lockstep ? wake + lockstep_timeout_ns : std::max(deadline, wake) + timeout_ns);
    if (row.sample.reading.status == HardwareStatus::ok) {
      // Runaway: 0 V at once (the row says so), then the common stop. Rare, so the string may allocate.
      if (std::string why = divergence_of(row.sample); !why.empty()) {
        link.write_voltage(0.0);
        row.sample.voltage_v = 0.0;
        row.wake_ns = wake;
        row.deadline_ns = deadline;
        row.done_ns = now_ns();
        if (!writer.push(row)) ++run.log_dropped;
        run.reason = "diverged";
        run.diverged_why = std::move(why);
        run.diverged_at_s = row.sample.time_s;
        ++k;
        break;
      }
    }
    row.wake_ns = wake;
    row.deadline_ns = deadline;
    row.done_ns = now_ns();
    if (row.sample.reading.status == HardwareStatus::ok) run.last_answer_ns = row.done_ns;
    if (!writer.push(row)) ++run.log_dropped;
    if (!o.lockstep && row.done_ns > deadline + ts_ns) ++run.overruns;
    if (loop.stop() != LoopStop::running) {
      run.reason = status_name(loop.stop());
      ++k;
      break;
    }
  }
  if (signal != 0) run.reason = signal == SIGINT ? "SIGINT" : "SIGTERM";
  run.samples_run = k;
  return run;
}

/// The period's jitter |period − Ts| [µs] of every logged sample after the first.
std::vector<double> period_jitter_us(const LogWriter& writer, double ts) {
  auto jitter = writer.period_us_;
  for (double& p : jitter) p = std::abs(p - ts * 1e6);
  return jitter;
}

json timing_json(const LogWriter& writer, const std::vector<double>& jitter, const PeriodicRun& run,
                 const RealtimeSetup& realtime) {
  return {{"samples", writer.rows},
          {"overruns", run.overruns},
          {"period_jitter_p50_us", percentile(jitter, 0.50)},
          {"period_jitter_p99_us", percentile(jitter, 0.99)},
          {"period_jitter_max_us", jitter.empty() ? 0.0 : *std::max_element(jitter.begin(), jitter.end())},
          {"wake_latency_p50_us", percentile(writer.latency_us_, 0.50)},
          {"wake_latency_p99_us", percentile(writer.latency_us_, 0.99)},
          {"wake_latency_max_us", writer.latency_us_.empty() ? 0.0
                                  : *std::max_element(writer.latency_us_.begin(), writer.latency_us_.end())},
          {"log_rows_dropped", run.log_dropped},
          {"sched_fifo", realtime.sched_fifo},
          {"memory_locked", realtime.memory_locked}};
}

/// The link's counters since `before` (the warm-up reads are not the run's).
LinkCounters counters_since(const Link& link, const LinkCounters& before) {
  LinkCounters c = link.counters();
  c.requests -= before.requests;
  c.answers -= before.answers;
  c.lost -= before.lost;
  c.late -= before.late;
  c.duplicate -= before.duplicate;
  c.refused -= before.refused;
  c.ignored -= before.ignored;
  c.rejected -= before.rejected;
  c.bad_tag -= before.bad_tag;
  return c;
}

/// Why the run stopped, in words ("" when it completed).
std::string stop_message(const PeriodicRun& run, const LogWriter& writer, const RtOptions& o) {
  const std::string& reason = run.reason;
  if (reason == "diverged")
    return "the run diverged at t = " + std::to_string(run.diverged_at_s) + " s: " + run.diverged_why;
  if (reason == "log_write_failed")
    return "writing log.csv failed (" + writer.error() + ") after " + std::to_string(writer.rows) +
           " rows; the rows written are kept";
  if (reason == "hardware_silent")
    return "the hardware stopped answering (" + std::to_string(o.silent_periods) + " periods without an answer)";
  if (reason == "hardware_fault")
    return "the hardware reported a fault for " + std::to_string(o.fault_periods) + " periods in a row";
  if (reason == "SIGINT" || reason == "SIGTERM") return "stopped by " + reason;
  if (reason == "lag")
    return "the loop fell more than " + std::to_string(o.lag_periods) + " periods behind schedule";
  return "";
}

/// fig_jitter.png drawn into the staging folder by dcservo.plot_rt; its name, or "" when not drawn.
std::string draw_jitter_figure(const RtOptions& o, const io::OutputDirectory& out) {
  if (!o.plots) return "";
  if (io::run_python_module(o.python, "dcservo.plot_rt", {out.staging().string()}) != 0) {
    std::cerr << "notice: the jitter figure was not drawn (" << io::safe_text(o.python)
              << " with matplotlib failed); the timing data is in log.csv (wake_latency_us, period_us)\n";
    return "";
  }
  return "fig_jitter.png";
}

/// §9 figures from the measured angle, without those the measured run cannot give.
json measured_figures_json(const Figures& f) {
  json j = io::figures_json(f);
  for_each_figure([&](const auto& c) {
    if (c.needs_truth()) j.erase(std::string(c.name));
  });
  return j;
}

}  // namespace

/// The scenario with only the controller --controller names (the first when it is empty).
io::Scenario with_chosen_controller(io::Scenario sc, const std::string& name) {
  if (name.empty() || sc.controllers.empty()) return sc;
  std::vector<std::string_view> names;
  for (const auto& c : sc.controllers) {
    if (c.name == name) {
      const io::ControllerSpec chosen = c;
      sc.controllers = {chosen};
      return sc;
    }
    names.push_back(c.name);
  }
  std::string known;
  for (auto n : names) known += (known.empty() ? "" : ", ") + std::string(n);
  throw refusal("--controller '" + io::safe_text(name) + "': no such controller in " + sc.source +
                io::did_you_mean(name, names) + " (the scenario has: " + io::safe_text(known) + ")");
}

int run_rt(const RtOptions& o) {
  // Everything that can refuse comes first: nothing is sent or written before it passes.
  const io::Scenario sc = with_chosen_controller(io::load_scenario_file(o.scenario_path), o.controller);
  if (sc.controllers.empty()) throw refusal(sc.source + ": no [[controller]] to run");
  const Endpoint endpoint = parse_endpoint(o.hardware, "--hardware");
  refuse_bad_options(o);
  const std::optional<AuthKey> key = link_key(o, endpoint);
  const io::ControllerSpec& spec = sc.controllers.front();
  const double ts = sc.sample_time_s;
  const auto ts_ns = std::int64_t(std::llround(ts * 1e9));
  const AnyController<double> controller = io::make_controller<double>(spec);
  const double cost_ns = refuse_slow_controller(sc, controller, ts_ns);
  const std::uint64_t samples = sc.loop_settings().sample_count();
  // The output folder and log.csv before the hello: a folder that cannot be used is refused before
  // anything is sent (the staging folder goes away with a refusal).
  io::OutputDirectory out(o.out_dir);
  auto writer = std::make_unique<LogWriter>(out.stage("log.csv"), samples, ts, sc.nominal);
  std::unique_ptr<Link> link = open_link(endpoint, key ? &*key : nullptr);
  const BoardInfo board = link->hello(std::uint64_t(ts_ns), o.hello_timeout);
  if (board.counts_per_rev < 1)  // int: a u32 ≥ 2^31 wrapped (each link refuses it too)
    throw refusal("--hardware '" + o.hardware + "': the board reports counts_per_rev outside 1 to " +
                  std::to_string(kMaxCountsPerRev));
  const HardwareLoopSettings<double> settings = loop_settings(sc, board, o);
  if (!o.quiet) announce(sc, board, settings);
  Loop loop(settings, sc.reference, controller);
  warm_up(*link, ts_ns, o);
  const LinkCounters before = link->counters();

  const RealtimeSetup realtime = enter_realtime(o.priority, o.realtime);
  if (!realtime.notice.empty() && !o.quiet) std::cerr << realtime.notice << "\n";
  StopSignals signals;
  const PeriodicRun run = run_periodic(loop, *link, *writer, o, ts_ns, samples);
  link->write_voltage(0.0);
  const std::int64_t stop_ns = now_ns();
  link->bye();
  const bool log_ok = writer->finish();
  signals.release();
  PeriodicRun ran = run;
  if (!log_ok && ran.reason != "log_write_failed" && ran.reason != "diverged") ran.reason = "log_write_failed";

  // Summary (docs/model.md §14): §9 figures from the measured angle, timing, link, stop.
  const Figures f = writer->figures();
  json summary;
  summary["scenario"] = {{"name", sc.name}, {"source", sc.source}, {"sample_time_s", ts}, {"duration_s", sc.duration_s}};
  summary["controller"] = {{"type", std::string(io::to_string(spec.type()))}, {"name", spec.name},
                           {"step_cost_us", cost_ns * 1e-3}};
  char session_hex[17];
  std::snprintf(session_hex, sizeof session_hex, "%016" PRIx64, board.session_id);
  summary["hardware"] = {{"endpoint", o.hardware}, {"protocol_version", board.version},
                         {"counts_per_rev", board.counts_per_rev}, {"voltage_limit_v", settings.voltage_limit_v},
                         {"session_id", session_hex}, {"authenticated", key.has_value()}};
  summary["figures"] = measured_figures_json(f);
  const std::vector<double> jitter = period_jitter_us(*writer, ts);
  summary["timing"] = timing_json(*writer, jitter, ran, realtime);
  summary["timing"]["lockstep"] = o.lockstep;
  const LinkCounters c = counters_since(*link, before);
  summary["link"] = {{"requests", c.requests}, {"answers", c.answers}, {"lost", c.lost}, {"late", c.late},
                     {"duplicate", c.duplicate}, {"refused", c.refused}, {"ignored", c.ignored},
                     {"rejected", c.rejected}, {"bad_tag", c.bad_tag}};
  const bool completed = ran.reason == "completed" && run.samples_run == samples;
  const std::string message = stop_message(ran, *writer, o);
  summary["diverged"] = ran.reason == "diverged";
  summary["stop"] = {{"reason", ran.reason},
                     {"diverged_at_s", ran.reason == "diverged" ? json(ran.diverged_at_s) : json(nullptr)},
                     {"completed", completed},
                     {"message", message},
                     {"samples_run", run.samples_run},
                     {"last_answer_to_zero_volt_ms",
                      run.last_answer_ns > 0 ? json(double(stop_ns - run.last_answer_ns) * 1e-6) : json(nullptr)}};
  const std::string figure = log_ok ? draw_jitter_figure(o, out) : std::string();
  summary["timing"]["figure"] = figure.empty() ? json(nullptr) : json(figure);
  try {
    out.write_text("summary.json", summary.dump(2) + "\n");
    // The motor's constants beside the log, for `dcservo identify` (docs/model.md §11); the counts are the board's.
    json constants = io::log_constants_json(sc);
    constants["counts_per_output_rev"] = board.counts_per_rev;
    out.write_text("log.json", constants.dump(2) + "\n");
  } catch (const std::exception& e) {
    if (log_ok) throw;
    // The disk that refused the log may refuse the summary too: keep the log that was written.
    std::cerr << "error: summary.json not written (" << e.what() << ")\n";
  }
  out.commit();

  if (!o.quiet) {
    std::cout << sc.name << ": " << spec.name << " on " << o.hardware << ", " << writer->rows << " samples, rms error "
              << f.rms_error_deg << " deg (measured angle), overruns " << run.overruns << ", period jitter p99 "
              << percentile(jitter, 0.99) << " us, lost " << c.lost << "\nwrote "
              << (o.out_dir / "log.csv").string() << " and " << (o.out_dir / "summary.json").string() << "\n";
  }
  if (!completed) {
    std::cerr << "error: " << message << "; 0 V commanded after " << run.samples_run << " of " << samples
              << " samples\n";
    return ran.reason == "diverged" ? 3 : 1;
  }
  return 0;
}

}  // namespace dcservo::rt
