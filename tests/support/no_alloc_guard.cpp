// Counting the calling thread's heap allocations while armed: replacement global allocation
// functions in a plain build; under a sanitizer, the hooks its allocator calls for each block.
#include "support/no_alloc_guard.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdlib>
#include <new>

// Under a sanitizer its own malloc and operator new must stay the only ones (it owns every
// block, and clang's static TSan runtime defines operator new so that a second definition does
// not link); its allocator calls hooks for every block instead. gcc says so with
// __SANITIZE_*__, clang (before 17) only through __has_feature.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SHAKE_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define SHAKE_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define SHAKE_THREAD_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SHAKE_THREAD_SANITIZED 1
#endif
#endif
#if defined(SHAKE_SANITIZED)
#include <sanitizer/allocator_interface.h>
#endif

namespace {

// Plain thread_locals (no constructor), so reading them inside malloc can never recurse.
thread_local std::size_t t_armed = 0;
thread_local std::size_t t_allocations = 0;
thread_local std::size_t t_deallocations = 0;

inline void note_allocation() noexcept {
  if (t_armed > 0) ++t_allocations;
}
inline void note_deallocation(const void* p) noexcept {
  if (p != nullptr && t_armed > 0) ++t_deallocations;
}

#if defined(SHAKE_SANITIZED)
// Called by the sanitizer's allocator for every block: malloc & co. and operator new alike.
void on_malloc(const volatile void*, std::size_t) {
  note_allocation();
}
void on_free(const volatile void* p) {
  note_deallocation(const_cast<const void*>(p));
}
[[maybe_unused]] const int hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);

}  // namespace
#else
// operator new is counted once, in the interposed malloc underneath.
void* allocate(std::size_t n, std::size_t alignment) {
  if (n == 0) n = 1;
  if (alignment < sizeof(void*)) alignment = sizeof(void*);
  for (;;) {
    void* p = nullptr;
    if (alignment <= alignof(std::max_align_t)) {
      p = std::malloc(n);
    } else if (posix_memalign(&p, alignment, n) != 0) {
      p = nullptr;
    }
    if (p != nullptr) return p;
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* allocate_nothrow(std::size_t n, std::size_t alignment) noexcept {
  try {
    return allocate(n, alignment);
  } catch (...) {
    return nullptr;
  }
}

void release(void* p) noexcept {
  std::free(p);
}

constexpr std::size_t kDefault = alignof(std::max_align_t);
std::size_t al(std::align_val_t a) {
  return static_cast<std::size_t>(a);
}

}  // namespace

// ---- operator new / delete: every replaceable overload ---------------------------------------
void* operator new(std::size_t n) {
  return allocate(n, kDefault);
}
void* operator new[](std::size_t n) {
  return allocate(n, kDefault);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return allocate_nothrow(n, kDefault);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return allocate_nothrow(n, kDefault);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return allocate(n, al(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return allocate(n, al(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow(n, al(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate_nothrow(n, al(a));
}
void operator delete(void* p) noexcept {
  release(p);
}
void operator delete[](void* p) noexcept {
  release(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  release(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  release(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  release(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  release(p);
}

// ---- the C allocator: glibc's own implementation stays underneath (__libc_*) -----------------
extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t alignment, std::size_t n);
void __libc_free(void* p);

void* malloc(std::size_t n) noexcept {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  note_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) noexcept {
  note_deallocation(p);
  __libc_free(p);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  note_allocation();
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  note_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  note_allocation();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif  // SHAKE_SANITIZED

namespace shake::test {

AllocationProbe::AllocationProbe() noexcept
    : alloc_start_(t_allocations), free_start_(t_deallocations) {
  ++t_armed;
}

AllocationProbe::~AllocationProbe() {
  disarm();
}

void AllocationProbe::disarm() noexcept {
  if (!armed_) return;
  alloc_end_ = t_allocations;
  free_end_ = t_deallocations;
  --t_armed;
  armed_ = false;
}

std::size_t AllocationProbe::allocations() const noexcept {
  return (armed_ ? t_allocations : alloc_end_) - alloc_start_;
}

std::size_t AllocationProbe::deallocations() const noexcept {
  return (armed_ ? t_deallocations : free_end_) - free_start_;
}

NoAllocGuard::NoAllocGuard(const char* what, const char* file, int line) noexcept
    : what_(what), file_(file), line_(line) {}

NoAllocGuard::~NoAllocGuard() {
  probe_.disarm();  // before reporting: gtest allocates
  if (probe_.allocations() > 0 || probe_.deallocations() > 0) {
    ADD_FAILURE_AT(file_, line_) << what_ << ": " << probe_.allocations()
                                 << " heap allocation(s) and " << probe_.deallocations()
                                 << " deallocation(s) while the no-allocation guard was armed";
  }
}

bool under_sanitizer() noexcept {
#if defined(SHAKE_SANITIZED)
  return true;
#else
  return false;
#endif
}

bool under_thread_sanitizer() noexcept {
#if defined(SHAKE_THREAD_SANITIZED)
  return true;
#else
  return false;
#endif
}

}  // namespace shake::test
