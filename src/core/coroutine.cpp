#include "locoman/core/coroutine.hpp"

#include <sys/mman.h>
#include <ucontext.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "locoman/core/error.hpp"

// GCC says __SANITIZE_ADDRESS__, clang (the fuzz build) __has_feature(address_sanitizer).
#if defined(__SANITIZE_ADDRESS__)
#define LOCOMAN_ASAN_FIBERS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LOCOMAN_ASAN_FIBERS 1
#endif
#endif
#if defined(LOCOMAN_ASAN_FIBERS)
#include <sanitizer/common_interface_defs.h>
#endif

namespace locoman {

struct Coroutine::Impl {
  ucontext_t caller;
  ucontext_t self;
};

namespace {
constexpr std::size_t kMaxErrorChars = 255;

std::size_t pageBytes() {
  const long p = sysconf(_SC_PAGESIZE);
  return p > 0 ? static_cast<std::size_t>(p) : 4096u;
}
}  // namespace

Coroutine::Coroutine(std::size_t stack_bytes) {
  if (stack_bytes < 16384) throw Error("Coroutine: stack of " + std::to_string(stack_bytes) + " bytes is below 16 KiB");
  const std::size_t page = pageBytes();
  stack_bytes_ = (stack_bytes + page - 1) / page * page;
  mapping_bytes_ = stack_bytes_ + page;
  mapping_ = mmap(nullptr, mapping_bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_STACK, -1, 0);
  if (mapping_ == MAP_FAILED) {
    mapping_ = nullptr;
    throw Error("Coroutine: cannot map a stack of " + std::to_string(stack_bytes_) + " bytes");
  }
  // The lowest page is the guard: the stack grows down into it on overflow.
  if (mprotect(mapping_, page, PROT_NONE) != 0) {
    munmap(mapping_, mapping_bytes_);
    throw Error("Coroutine: cannot protect the stack guard page");
  }
  stack_ = static_cast<char*>(mapping_) + page;
  impl_ = new Impl;
  std::memset(impl_, 0, sizeof(Impl));
  error_.reserve(kMaxErrorChars);
}

Coroutine::~Coroutine() {
  delete impl_;
  if (mapping_ != nullptr) munmap(mapping_, mapping_bytes_);
}

void Coroutine::start(BodyFn fn, void* arg) {
  if (status_ == Status::kRunning) throw Error("Coroutine::start called from inside the running body");
  if (fn == nullptr) throw Error("Coroutine::start: no body");
  fn_ = fn;
  arg_ = arg;
  yields_ = 0;
  error_.clear();
  exception_ = nullptr;
  if (getcontext(&impl_->self) != 0) throw Error("Coroutine::start: getcontext failed");
  impl_->self.uc_stack.ss_sp = stack_;
  impl_->self.uc_stack.ss_size = stack_bytes_;
  impl_->self.uc_link = nullptr;  // the body never returns through uc_link: run() switches back itself
  const auto p = reinterpret_cast<std::uintptr_t>(this);
  makecontext(&impl_->self, reinterpret_cast<void (*)()>(&Coroutine::entry), 2,
              static_cast<unsigned>(p & 0xffffffffu), static_cast<unsigned>((static_cast<std::uint64_t>(p) >> 32) & 0xffffffffu));
  status_ = Status::kSuspended;
}

void Coroutine::entry(unsigned lo, unsigned hi) {
  const std::uintptr_t p = static_cast<std::uintptr_t>((static_cast<std::uint64_t>(hi) << 32) | lo);
  reinterpret_cast<Coroutine*>(p)->run();
}

void Coroutine::run() {
#ifdef LOCOMAN_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(nullptr, &asan_caller_bottom_, &asan_caller_size_);
#endif
  try {
    fn_(*this, arg_);
    status_ = Status::kDone;
  } catch (const std::exception& e) {
    exception_ = std::current_exception();
    error_.assign(e.what(), std::min(kMaxErrorChars, std::strlen(e.what())));
    status_ = Status::kFailed;
  } catch (...) {
    exception_ = std::current_exception();
    error_.assign("non-standard exception");
    status_ = Status::kFailed;
  }
  switchToCaller(true);
}

bool Coroutine::resume() {
  if (status_ == Status::kRunning) throw Error("Coroutine::resume called from inside the running body");
  if (status_ != Status::kSuspended) return false;
  status_ = Status::kRunning;
#ifdef LOCOMAN_ASAN_FIBERS
  void* fake_stack = nullptr;
  __sanitizer_start_switch_fiber(&fake_stack, stack_, stack_bytes_);
#endif
  swapcontext(&impl_->caller, &impl_->self);
#ifdef LOCOMAN_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(fake_stack, nullptr, nullptr);
#endif
  return status_ == Status::kSuspended;
}

void Coroutine::yield() {
  if (status_ != Status::kRunning) throw Error("Coroutine::yield called outside the running body");
  status_ = Status::kSuspended;
  ++yields_;
  switchToCaller(false);
  status_ = Status::kRunning;
}

void Coroutine::switchToCaller(bool finishing) {
#ifdef LOCOMAN_ASAN_FIBERS
  // A finished body's fake stack is released (nullptr): this context never resumes.
  __sanitizer_start_switch_fiber(finishing ? nullptr : &asan_fake_stack_, asan_caller_bottom_, asan_caller_size_);
#else
  (void)finishing;
#endif
  swapcontext(&impl_->self, &impl_->caller);
#ifdef LOCOMAN_ASAN_FIBERS
  __sanitizer_finish_switch_fiber(asan_fake_stack_, &asan_caller_bottom_, &asan_caller_size_);
#endif
}

void Coroutine::rethrowIfFailed() const {
  if (status_ == Status::kFailed && exception_) std::rethrow_exception(exception_);
}

}  // namespace locoman
