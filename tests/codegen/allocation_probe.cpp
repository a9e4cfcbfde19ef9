// Counts the heap allocations of a generated model (terminus generate) after its initialize:
// 10^4 steps, and the test expects none. Built against the model by generated_model_test.sh,
// with MODEL the model's name. It replaces malloc and its kin (glibc's documented way,
// "Replacing malloc", over its __libc_ functions), which operator new and Eigen both call.
#include MODEL_HEADER

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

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
void* memalign(size_t alignment, size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** p, size_t alignment, size_t n) {
  count();
  *p = __libc_memalign(alignment, n);
  return *p ? 0 : ENOMEM;
}
void* aligned_alloc(size_t alignment, size_t n) {
  count();
  return __libc_memalign(alignment, n);
}
void free(void* p) { __libc_free(p); }
}

#define CALL_INNER(model, function) model##_##function
#define CALL(model, function) CALL_INNER(model, function)
#define TYPE(model) CALL(model, model)

int main() {
  static CALL(MODEL, model) m;
  // The counter counts: a malloc here must be seen (else zero below would prove nothing).
  counting = true;
  void* volatile probe = std::malloc(64);
  std::free(probe);
  counting = false;
  if (allocations.load() != 1) {
    std::fprintf(stderr, "the allocation counter does not count (%ld)\n", allocations.load());
    return 1;
  }
  allocations = 0;
  if (CALL(MODEL, initialize)(m) != 0) {
    std::fprintf(stderr, "initialize: %s: %s\n", m.fault_block, m.fault_message);
    return 1;
  }
  counting = true;
  int status = 0;
  for (int i = 0; i < 10000 && status == 0; ++i) status = CALL(MODEL, step)(m);
  counting = false;
  if (status != 0) {
    std::fprintf(stderr, "step: %s: %s\n", m.fault_block, m.fault_message);
    return 1;
  }
  std::printf("%ld allocations in 10^4 steps after initialize, to t = %.17g\n", allocations.load(), m.time);
  return allocations.load() == 0 ? 0 : 1;
}
