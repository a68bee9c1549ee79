#include "hil/socketcan_arm_backend.hpp"

#include <poll.h>

#include <cerrno>

#include "locoman/core/error.hpp"
#include "locoman/runtime/monotonic_clock.hpp"

namespace locoman::hil {
namespace {

constexpr std::uint32_t kCanErrBusOff = 0x40;

}  // namespace

SocketCanArmBackend::SocketCanArmBackend(SocketCanBus& bus, const SocketCanArmBackendOptions& options)
    : bus_(bus), options_(options), t0_ns_(monotonicClockNs()) {
  if (options_.reply_wait_ns < 0 || options_.reply_wait_ns > 50'000'000)
    throw Error("arm backend: reply_wait_ns must be in [0, 50 ms]");
  if (!options_.can_log_path.empty())
    log_ = std::make_unique<CandumpWriter>(options_.can_log_path, bus_.interfaceName());
  stats_.latency_ns.reserve(options_.max_latency_samples);
}

SocketCanArmBackend::~SocketCanArmBackend() = default;

void SocketCanArmBackend::startClock() { t0_ns_ = monotonicClockNs(); }

void SocketCanArmBackend::logCanTraffic(const std::string& path) {
  log_ = std::make_unique<CandumpWriter>(path, bus_.interfaceName());
}

double SocketCanArmBackend::elapsedSeconds() const { return static_cast<double>(monotonicClockNs() - t0_ns_) * 1e-9; }

void SocketCanArmBackend::flushLog() {
  if (log_) log_->flush();
}

void SocketCanArmBackend::take(const CanFrame& f, std::int64_t now_ns) {
  ++stats_.frames_received;
  if (log_) log_->write(static_cast<std::uint64_t>((now_ns - t0_ns_) / 1000), f);
  if (!pending_.push_back(f)) ++stats_.rx_overflow;
}

bool SocketCanArmBackend::read(std::uint64_t tick, CycleInput& in) {
  if (finished_) return false;
  CanFrame f;
  // One clock read for all frames, and only for the log: syscalls are costly under UML.
  const std::int64_t now = log_ ? monotonicClockNs() : 0;
  while (bus_.receive(f)) take(f, now);
  in = CycleInput{};
  in.tick = tick;
  const bool bus_off = bus_.state() == CanBusState::kBusOff;
  if (bus_off && !reported_bus_off_) {
    CanFrame e;
    e.error = true;
    e.id = kCanErrBusOff;
    e.dlc = 8;
    in.can_rx.push_back(e);
  }
  reported_bus_off_ = bus_off;
  for (const CanFrame& p : pending_)
    if (!in.can_rx.push_back(p)) ++stats_.rx_overflow;
  pending_.clear();
  in.command.stop = stop_flag_ && *stop_flag_;
  return true;
}

void SocketCanArmBackend::write(const CycleOutput& out) {
  bool sent = false;
  std::int64_t t_send = 0;
  const std::int64_t now = out.can_tx.empty() ? 0 : monotonicClockNs();
  for (const CanFrame& f : out.can_tx) {
    if (bus_.send(f) != CanSendResult::kOk) {
      ++stats_.send_failures;
      continue;
    }
    ++stats_.frames_sent;
    if (log_) log_->write(static_cast<std::uint64_t>((now - t0_ns_) / 1000), f);
    sent = true;
    t_send = now;
  }
  if (!sent || options_.reply_wait_ns == 0) return;
  // Wait for the reply (on the master id); anything else received meanwhile is kept too.
  // No receive() before the first poll: the reply cannot be there yet, and under UML
  // every system call costs about 0.1 ms. After the reply the rest is left for read().
  const std::int64_t deadline = t_send + options_.reply_wait_ns;
  pollfd pfd{bus_.fd(), POLLIN, 0};
  std::int64_t now_ns = t_send;
  for (;;) {
    const std::int64_t left = deadline - now_ns;
    if (left <= 0) {
      ++stats_.reply_timeouts;
      return;
    }
    timespec ts{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
    const int r = ppoll(&pfd, 1, &ts, nullptr);
    if (r < 0 && errno != EINTR) throw Error("arm backend: poll on the CAN socket failed");
    now_ns = monotonicClockNs();
    if (r > 0 && (pfd.revents & POLLIN)) {
      CanFrame f;
      while (bus_.receive(f)) {
        take(f, now_ns);
        if (!f.error && !f.extended && f.id == options_.reply_id) {
          if (stats_.latency_ns.size() < stats_.latency_ns.capacity()) stats_.latency_ns.push_back(now_ns - t_send);
          return;
        }
      }
    }
  }
}

}  // namespace locoman::hil
