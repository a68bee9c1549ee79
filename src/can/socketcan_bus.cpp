// SocketCAN raw socket bus. The only file in src/ that includes socket headers.

#include "locoman/can/socketcan_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "locoman/core/error.hpp"

namespace locoman {

// Our error-class constants restate the kernel's; keep them in step.
static_assert(can_error::kBusOff == CAN_ERR_BUSOFF, "CAN_ERR_BUSOFF");
static_assert(can_error::kController == CAN_ERR_CRTL, "CAN_ERR_CRTL");
static_assert(can_error::kRestarted == CAN_ERR_RESTARTED, "CAN_ERR_RESTARTED");
static_assert(can_error::kCtrlTxPassive == CAN_ERR_CRTL_TX_PASSIVE, "CAN_ERR_CRTL_TX_PASSIVE");
static_assert(can_error::kCtrlRxPassive == CAN_ERR_CRTL_RX_PASSIVE, "CAN_ERR_CRTL_RX_PASSIVE");
static_assert(can_error::kCtrlTxWarning == CAN_ERR_CRTL_TX_WARNING, "CAN_ERR_CRTL_TX_WARNING");
static_assert(can_error::kCtrlActive == CAN_ERR_CRTL_ACTIVE, "CAN_ERR_CRTL_ACTIVE");
static_assert(can_error::kErrorFrameDlc == CAN_ERR_DLC, "CAN_ERR_DLC");
static_assert(sizeof(struct can_frame) == 16, "classic can_frame is 16 bytes");

namespace {

std::string errnoText(int e) { return std::string(std::strerror(e)) + " (errno " + std::to_string(e) + ")"; }

/// Frames consumed internally (error frames, malformed reads) per receive()
/// call at most, so a storm of them can never keep the caller inside receive().
constexpr int kMaxSkippedPerReceive = 64;

bool queryFlags(int fd, const std::string& name, short& flags, int& err) {
  struct ifreq ifr;
  std::memset(&ifr, 0, sizeof(ifr));
  std::strncpy(ifr.ifr_name, name.c_str(), IFNAMSIZ - 1);
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) < 0) {
    err = errno;
    return false;
  }
  flags = ifr.ifr_flags;
  return true;
}

bool checkInterface(int fd, const std::string& name, std::string* why) {
  if (name.empty() || name.size() >= IFNAMSIZ) {
    if (why) *why = "invalid CAN interface name '" + name + "' (1.." + std::to_string(IFNAMSIZ - 1) + " characters)";
    return false;
  }
  if (if_nametoindex(name.c_str()) == 0) {
    if (why)
      *why = "CAN interface '" + name + "' does not exist (" + errnoText(errno) +
             "); for a virtual one: ip link add dev " + name + " type vcan && ip link set up " + name;
    return false;
  }
  short flags = 0;
  int err = 0;
  if (!queryFlags(fd, name, flags, err)) {
    if (why) *why = "cannot read the flags of CAN interface '" + name + "': " + errnoText(err);
    return false;
  }
  if (!(flags & IFF_UP)) {
    if (why)
      *why = "CAN interface '" + name + "' is down; bring it up, e.g. ip link set " + name +
             " up type can bitrate 1000000 restart-ms 100 (vcan: ip link set up " + name + ")";
    return false;
  }
  return true;
}

canid_t toKernelId(const CanFrame& f) {
  if (f.error) return (f.id & CAN_ERR_MASK) | CAN_ERR_FLAG;
  canid_t id = f.extended ? ((f.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (f.id & CAN_SFF_MASK);
  if (f.rtr) id |= CAN_RTR_FLAG;
  return id;
}

}  // namespace

CanIdFilter CanIdFilter::exact(std::uint32_t id, bool extended) {
  return withMask(id, extended ? CanFrame::kExtendedMask : CanFrame::kStandardMask, extended);
}

CanIdFilter CanIdFilter::withMask(std::uint32_t id, std::uint32_t mask, bool extended) {
  CanIdFilter f;
  f.id = id;
  f.mask = mask;
  f.extended = extended;
  return f;
}

bool SocketCanBus::kernelHasCan(std::string* why) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    if (why) {
      *why = (e == EAFNOSUPPORT || e == EPROTONOSUPPORT)
                 ? "kernel has no CAN support (socket(PF_CAN, SOCK_RAW, CAN_RAW): " + errnoText(e) +
                       "); load the can and can-raw modules, or run inside hil/run-vcan-tests.sh"
                 : "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " + errnoText(e);
    }
    return false;
  }
  close(fd);
  return true;
}

bool SocketCanBus::interfaceUp(const std::string& name, std::string* why) {
  int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) {
    if (why) *why = "cannot open a socket to query interface '" + name + "': " + errnoText(errno);
    return false;
  }
  const bool ok = checkInterface(fd, name, why);
  close(fd);
  return ok;
}

SocketCanBus::SocketCanBus(const SocketCanOptions& options) : options_(options) {
  const std::string& name = options_.interface;
  for (const auto& f : options_.filters) {
    const std::uint32_t limit = f.extended ? CanFrame::kExtendedMask : CanFrame::kStandardMask;
    if ((f.id & ~limit) || (f.mask & ~limit))
      throw Error("SocketCanBus '" + name + "': filter id/mask does not fit " + (f.extended ? "29" : "11") + " bits");
  }
  fd_ = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd_ < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT)
      throw Error("SocketCanBus '" + name + "': kernel has no CAN support (socket(PF_CAN): " + errnoText(e) +
                  "); load can, can-raw (and vcan) or run the vcan harness hil/run-vcan-tests.sh");
    throw Error("SocketCanBus '" + name + "': socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " + errnoText(e));
  }
  auto fail = [&](const std::string& msg) {
    close(fd_);
    fd_ = -1;
    throw Error("SocketCanBus '" + name + "': " + msg);
  };
  std::string why;
  if (!checkInterface(fd_, name, &why)) fail(why);

  // Filters before bind, so no unwanted frame is ever queued.
  std::vector<struct can_filter> kf;
  for (const auto& f : options_.filters) {
    struct can_filter k;
    // Match the format flag and the RTR flag too: only data frames of that format pass.
    k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0);
    k.can_mask = f.mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
    kf.push_back(k);
  }
  if (!options_.filters.empty()) {
    if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(), static_cast<socklen_t>(kf.size() * sizeof(kf[0]))) < 0)
      fail("setsockopt(CAN_RAW_FILTER) failed: " + errnoText(errno));
  }
  can_err_mask_t err_mask = options_.error_frames ? CAN_ERR_MASK : 0;
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) < 0)
    fail("setsockopt(CAN_RAW_ERR_FILTER) failed: " + errnoText(errno));
  int own = options_.receive_own_frames ? 1 : 0;
  if (setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof(own)) < 0)
    fail("setsockopt(CAN_RAW_RECV_OWN_MSGS) failed: " + errnoText(errno));
  int one = 1;
  if (setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one)) < 0)
    fail("setsockopt(SO_RXQ_OVFL) failed: " + errnoText(errno));
  if (options_.receive_buffer_bytes > 0) {
    int n = options_.receive_buffer_bytes;
    if (setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &n, sizeof(n)) < 0)
      fail("setsockopt(SO_RCVBUF) failed: " + errnoText(errno));
  }
  const int fl = fcntl(fd_, F_GETFL, 0);
  if (fl < 0 || fcntl(fd_, F_SETFL, fl | O_NONBLOCK) < 0) fail("cannot make the socket non-blocking: " + errnoText(errno));

  struct sockaddr_can addr;
  std::memset(&addr, 0, sizeof(addr));
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(name.c_str()));
  if (addr.can_ifindex == 0) fail("interface vanished while opening: " + errnoText(errno));
  if (bind(fd_, reinterpret_cast<struct sockaddr*>(&addr), sizeof(addr)) < 0) {
    const int e = errno;
    if (e == ENODEV) fail("'" + name + "' is not a CAN interface (bind: " + errnoText(e) + ")");
    fail("bind failed: " + errnoText(e));
  }
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) close(fd_);
}

void SocketCanBus::noteState(CanBusState next) {
  if (next == state_) return;
  if (next == CanBusState::kBusOff) ++counters_.bus_off_events;
  if (next == CanBusState::kErrorPassive) ++counters_.error_passive_events;
  state_ = next;
}

CanSendResult SocketCanBus::send(const CanFrame& frame) {
  if (!isValidCanFrame(frame)) {
    ++counters_.tx_errors;
    return CanSendResult::kError;
  }
  struct can_frame k;
  std::memset(&k, 0, sizeof(k));
  k.can_id = toKernelId(frame);
  k.can_dlc = frame.dlc;
  std::memcpy(k.data, frame.data.data(), frame.dlc);
  const ssize_t n = write(fd_, &k, sizeof(k));
  if (n == static_cast<ssize_t>(sizeof(k))) {
    ++counters_.tx;
    return CanSendResult::kOk;
  }
  const int e = n < 0 ? errno : EIO;
  last_errno_ = e;
  if (e == ENOBUFS || e == EAGAIN) {
    // A bus-off controller stops its queue, so a full queue then means bus-off.
    if (state_ == CanBusState::kBusOff) {
      ++counters_.tx_dropped_bus_off;
      return CanSendResult::kBusOff;
    }
    ++counters_.tx_dropped_queue_full;
    return CanSendResult::kQueueFull;
  }
  if (e == ENETDOWN || e == ENXIO || e == ENODEV) {
    ++counters_.tx_dropped_down;
    return CanSendResult::kDown;
  }
  ++counters_.tx_errors;
  return CanSendResult::kError;
}

bool SocketCanBus::receive(CanFrame& out) {
  for (int skipped = 0; skipped <= kMaxSkippedPerReceive; ++skipped) {
    struct can_frame k;
    struct iovec iov;
    iov.iov_base = &k;
    iov.iov_len = sizeof(k);
    alignas(struct cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t)) * 2];
    struct msghdr msg;
    std::memset(&msg, 0, sizeof(msg));
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int e = errno;
      if (e == EAGAIN || e == EWOULDBLOCK) return false;
      if (e == EINTR) continue;
      last_errno_ = e;
      ++counters_.rx_errors;
      return false;
    }
    for (struct cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof(dropped));
        counters_.rx_dropped_queue_full = dropped;  // the kernel's count is cumulative
      }
    }
    if (n != static_cast<ssize_t>(sizeof(k)) || (msg.msg_flags & MSG_TRUNC) || k.can_dlc > CAN_MAX_DLEN) {
      // A CAN FD frame or a short read: not ours to interpret.
      ++counters_.rx_errors;
      continue;
    }
    CanFrame f;
    f.error = (k.can_id & CAN_ERR_FLAG) != 0;
    f.extended = !f.error && (k.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = !f.error && (k.can_id & CAN_RTR_FLAG) != 0;
    f.id = f.error ? (k.can_id & CAN_ERR_MASK) : (k.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK));
    f.dlc = k.can_dlc;
    std::memcpy(f.data.data(), k.data, f.dlc);
    if (f.error) {
      ++counters_.error_frames;
      last_error_ = f;
      if ((f.id & CAN_ERR_CRTL) && f.dlc >= 2 &&
          (f.data[1] & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)))
        ++counters_.rx_errors;
      noteState(stateAfterErrorFrame(state_, f));
      continue;
    }
    ++counters_.rx;
    out = f;
    return true;
  }
  return false;
}

}  // namespace locoman
