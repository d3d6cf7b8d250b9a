#pragma once

// Happens-before edges for ThreadSanitizer that it cannot see by itself. gRPC orders a reactor's
// reactions (none before its constructor has returned, OnDone after Finish and after every other
// reaction has returned) and runs a grpc::Alarm's callback after its Set, but it does so inside
// Debian's libgrpc, which is not built with TSan: without these, TSan reports e.g. OnDone's delete
// as racing with the thread that finished the call. No-ops in other builds.
//
// Usage: HappensBefore(tag) on the thread that hands over (after its last access), HappensAfter
// (tag) on the thread that takes over (before its first access). A tag is any address; several
// HappensBefore on one tag all happen before a later HappensAfter on it.

#if defined(__SANITIZE_THREAD__)
#define MSPDDP_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define MSPDDP_TSAN 1
#endif
#endif

#ifdef MSPDDP_TSAN
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace mspddp::server {

inline void HappensBefore(void* tag) {
#ifdef MSPDDP_TSAN
  __tsan_release(tag);
#else
  (void)tag;
#endif
}

inline void HappensAfter(void* tag) {
#ifdef MSPDDP_TSAN
  __tsan_acquire(tag);
#else
  (void)tag;
#endif
}

}  // namespace mspddp::server
