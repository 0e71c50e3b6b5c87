// Scratch memory kept per thread from one call to the next.
#pragma once

#include "feathers/core/version.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Lends this thread's scratch T for the lease's lifetime: the same T to
/// every call on the thread, so that its arrays keep their memory between
/// calls instead of faulting it in again. A lease taken on a thread whose T
/// is already lent (a call entered again from inside one) lends a fresh T
/// of its own, so that nothing is shared under a caller's feet.
template <class T>
class ScratchLease {
 public:
  ScratchLease() : kept_(!slot().busy) {
    if (kept_) slot().busy = true;
  }
  ~ScratchLease() {
    if (kept_) slot().busy = false;
  }
  ScratchLease(const ScratchLease&) = delete;
  ScratchLease& operator=(const ScratchLease&) = delete;

  T& get() { return kept_ ? slot().value : own_; }
  /// Whether get() is the thread's T (which outlives the lease).
  bool kept() const { return kept_; }

 private:
  struct Slot {
    T value{};
    bool busy = false;
  };
  static Slot& slot() {
    thread_local Slot s;
    return s;
  }

  bool kept_;
  T own_{};
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
