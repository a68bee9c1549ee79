#pragma once
/// @file
/// A stackful coroutine on one thread (ucontext), for spreading work that is
/// too long for one 1 kHz tick over several ticks by work done, never by time.
///
/// Semantics:
///  - The stack is allocated once, in the constructor (mmap, with a
///    PROT_NONE guard page below it so an overflow faults instead of
///    corrupting memory). start() / resume() / yield() allocate nothing.
///  - start(fn, arg) arms the body; nothing runs until resume().
///  - resume() switches to the body and runs it until it calls yield() or
///    returns; it returns true while the body is suspended (more to do) and
///    false once it has finished (normally or by an exception).
///  - yield() (only from inside the body) switches back to the resume() caller.
///  - An exception escaping the body is caught on the coroutine's own stack
///    (it never unwinds across the context switch); the coroutine is then
///    kFailed, error() holds its message and rethrowIfFailed() rethrows it in
///    the caller's context.
///  - A finished coroutine can be start()ed again (same stack). Destroying or
///    restarting a suspended one abandons its body: objects on its stack are
///    not destroyed, so only do that with bodies that hold no resources.
/// Interleaving is fixed by the calls alone, so runs are deterministic.
/// Works under AddressSanitizer (fiber-switch annotations).

#include <cstddef>
#include <exception>
#include <string>

namespace locoman {

class Coroutine {
 public:
  enum class Status { kIdle, kSuspended, kRunning, kDone, kFailed };
  using BodyFn = void (*)(Coroutine& self, void* arg);

  static constexpr std::size_t kDefaultStackBytes = 1u << 20;

  explicit Coroutine(std::size_t stack_bytes = kDefaultStackBytes);
  ~Coroutine();
  Coroutine(const Coroutine&) = delete;
  Coroutine& operator=(const Coroutine&) = delete;

  /// Arms `fn(*this, arg)`; throws if the coroutine is running.
  void start(BodyFn fn, void* arg);
  /// Arms a callable object (kept by reference: it must outlive the run).
  template <class F>
  void start(F& callable) {
    start([](Coroutine& self, void* p) { (*static_cast<F*>(p))(self); }, &callable);
  }

  /// Runs the body until its next yield() or its end; true while suspended.
  /// Calling it when idle, done or failed does nothing and returns false.
  bool resume();
  /// Suspends the body; only legal inside the body (throws otherwise).
  void yield();

  Status status() const { return status_; }
  bool suspended() const { return status_ == Status::kSuspended; }
  /// True between start() and the end of the body.
  bool active() const { return status_ == Status::kSuspended || status_ == Status::kRunning; }
  /// Number of yield() calls since start().
  long yields() const { return yields_; }
  /// Message of the exception that ended the body (empty otherwise).
  const std::string& error() const { return error_; }
  void rethrowIfFailed() const;
  std::size_t stackBytes() const { return stack_bytes_; }

 private:
  struct Impl;
  static void entry(unsigned lo, unsigned hi);
  void run();
  void switchToCaller(bool finishing);

  Impl* impl_ = nullptr;  // ucontext_t pair, kept out of the header
  void* mapping_ = nullptr;
  std::size_t mapping_bytes_ = 0;
  void* stack_ = nullptr;
  std::size_t stack_bytes_ = 0;
  BodyFn fn_ = nullptr;
  void* arg_ = nullptr;
  Status status_ = Status::kIdle;
  long yields_ = 0;
  std::string error_;
  std::exception_ptr exception_;
  // AddressSanitizer fiber bookkeeping (unused without ASan).
  void* asan_fake_stack_ = nullptr;
  const void* asan_caller_bottom_ = nullptr;
  std::size_t asan_caller_size_ = 0;
};

}  // namespace locoman
