// LD_PRELOAD shim for Debian's user-mode-linux 6.1 (linux.uml) on hosts whose
// XSAVE area is larger than the one UML was built for (Intel AMX: 11008 bytes;
// UML 6.1 passes 2696, the AVX-512 size).
//
// Why: the host kernel's PTRACE_SETREGSET(NT_X86_XSTATE) accepts only a buffer
// of exactly its full user XSAVE size and returns EFAULT otherwise, so UML
// panics when it starts init ("ptrace set fp regs failed, errno = 14").
// PTRACE_GETREGSET accepts a short buffer (truncated copy), so only the set
// side fails.
//
// What: for PTRACE_GETREGSET / PTRACE_SETREGSET with NT_X86_XSTATE and a
// buffer shorter than the host's XSAVE size, the call goes through a bounce
// buffer of the host's size. Get: the first iov_len bytes are copied back.
// Set: the caller's bytes are copied in, the rest is zero and every state
// component that does not lie wholly inside the caller's bytes is marked as in
// its initial state (cleared in XSTATE_BV), so AMX tile state (which no guest
// process can enable) is reset and all state UML knows about (x87, SSE, AVX,
// AVX-512, PKRU) is restored exactly. Every other call passes through. Used
// only by hil/run-vcan-tests.sh when it boots UML; never linked into locoman.
#include <cpuid.h>
#include <dlfcn.h>
#include <elf.h>
#include <sys/ptrace.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstring>

namespace {

constexpr std::size_t kBounceBytes = 64 * 1024;  // architectural XSAVE bound is below this
constexpr std::size_t kXstateBvOffset = 512;     // XSAVE header: XSTATE_BV (uncompacted format)
constexpr int kFirstExtendedComponent = 2;       // 0 x87 and 1 SSE live in the legacy area
constexpr int kMaxComponent = 63;

alignas(64) unsigned char g_bounce[kBounceBytes];      // gets
alignas(64) unsigned char g_set_bounce[kBounceBytes];  // sets: beyond the caller's bytes always zero

long raw_ptrace(long request, pid_t pid, void* addr, void* data) {
  return syscall(SYS_ptrace, request, pid, addr, data);
}

// Host kernel's user XSAVE size in bytes, learnt from the first full-size
// PTRACE_GETREGSET (the kernel truncates the bounce buffer to its size); 0 = unknown.
std::size_t g_host_bytes = 0;

long get_full(pid_t pid, void* addr, struct iovec* big) {
  big->iov_base = g_bounce;
  big->iov_len = kBounceBytes;
  const long rc = raw_ptrace(PTRACE_GETREGSET, pid, addr, big);
  if (rc == 0) g_host_bytes = big->iov_len;
  return rc;
}

// XSTATE_BV bits of components lying wholly inside the first len bytes.
// CPUID traps to the hypervisor in a VM (about 15 us each here), and UML makes
// these calls on every switch to a guest process: computed once per length.
std::uint64_t components_within(std::size_t len) {
  static std::size_t cached_len = 0;
  static std::uint64_t cached_mask = 0;
  if (len == cached_len) return cached_mask;
  std::uint64_t mask = 0x3;  // x87 and SSE: legacy area, always inside a UML buffer
  for (int i = kFirstExtendedComponent; i <= kMaxComponent; ++i) {
    unsigned size = 0, offset = 0, c = 0, d = 0;
    if (!__get_cpuid_count(0xD, static_cast<unsigned>(i), &size, &offset, &c, &d)) break;
    if (size == 0) continue;
    if (offset != 0 && offset + size <= len) mask |= (std::uint64_t{1} << i);
  }
  cached_len = len;
  cached_mask = mask;
  return mask;
}

long xstate_regset(long request, pid_t pid, void* addr, struct iovec* iov) {
  if (iov == nullptr || iov->iov_len < kXstateBvOffset + sizeof(std::uint64_t)) {
    return raw_ptrace(request, pid, addr, iov);
  }
  struct iovec big {};
  if (request == PTRACE_GETREGSET) {
    const long rc = get_full(pid, addr, &big);
    if (rc < 0) return raw_ptrace(request, pid, addr, iov);  // report the kernel's own answer
    const std::size_t n = big.iov_len < iov->iov_len ? big.iov_len : iov->iov_len;
    std::memcpy(iov->iov_base, g_bounce, n);
    if (n < big.iov_len) {
      unsigned char* bv_at = static_cast<unsigned char*>(iov->iov_base) + kXstateBvOffset;
      std::uint64_t bv = 0;
      std::memcpy(&bv, bv_at, sizeof bv);
      bv &= components_within(n);
      std::memcpy(bv_at, &bv, sizeof bv);
    }
    iov->iov_len = n;
    return rc;
  }
  if (g_host_bytes == 0 && get_full(pid, addr, &big) < 0) return raw_ptrace(request, pid, addr, iov);
  if (iov->iov_len >= g_host_bytes || g_host_bytes > kBounceBytes) return raw_ptrace(request, pid, addr, iov);
  // Only the first iov_len bytes are ever written here (UML uses one length), so
  // the rest stays zero; it is ignored anyway for components cleared in XSTATE_BV.
  std::memcpy(g_set_bounce, iov->iov_base, iov->iov_len);
  std::uint64_t bv = 0;
  std::memcpy(&bv, g_set_bounce + kXstateBvOffset, sizeof bv);
  bv &= components_within(iov->iov_len);
  std::memcpy(g_set_bounce + kXstateBvOffset, &bv, sizeof bv);
  big.iov_base = g_set_bounce;
  big.iov_len = g_host_bytes;
  return raw_ptrace(request, pid, addr, &big);
}

}  // namespace

extern "C" long ptrace(enum __ptrace_request request, ...) {
  va_list ap;
  va_start(ap, request);
  const pid_t pid = va_arg(ap, pid_t);
  void* addr = va_arg(ap, void*);
  void* data = va_arg(ap, void*);
  va_end(ap);
  if ((request == PTRACE_GETREGSET || request == PTRACE_SETREGSET) &&
      reinterpret_cast<std::uintptr_t>(addr) == NT_X86_XSTATE) {
    return xstate_regset(request, pid, addr, static_cast<struct iovec*>(data));
  }
  using ptrace_fn = long (*)(enum __ptrace_request, ...);
  static ptrace_fn next = reinterpret_cast<ptrace_fn>(dlsym(RTLD_NEXT, "ptrace"));
  if (next == nullptr) {
    errno = ENOSYS;
    return -1;
  }
  return next(request, pid, addr, data);
}
