// Counts heap allocations: it replaces malloc and its kin (glibc's documented way, "Replacing
// malloc", over its __libc_ functions) as well as operator new, since Eigen takes a matrix's
// storage from malloc, not from new. Under AddressSanitizer, whose allocator is malloc, only new
// is counted (counts_malloc is false). It defines the program's allocation functions: include it
// in one file of a program, a test program of its own.
#pragma once

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <functional>
#include <new>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
constexpr bool counts_malloc = false;
void* operator new(std::size_t n) {
  count();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
#else
constexpr bool counts_malloc = true;
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);
void* malloc(size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(size_t n, size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  count();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(size_t alignment, size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(size_t alignment, size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** result, size_t alignment, size_t n) {
  count();
  *result = __libc_memalign(alignment, n);
  return *result ? 0 : ENOMEM;
}
}
void* operator new(std::size_t n) {  // counted by malloc
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
#endif
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

// How many allocations `work` makes.
inline long allocations_during(const std::function<void()>& work) {
  allocations = 0;
  counting = true;
  work();
  counting = false;
  return allocations.load();
}
