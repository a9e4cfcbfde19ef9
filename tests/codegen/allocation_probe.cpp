// Counts the heap allocations of a generated model (terminus generate) after its initialize
// (tests/support/allocation_counter.hpp): 10^4 steps, and the test expects none. Built against
// the model by generated_model_test.sh, with MODEL the model's name.
#include MODEL_HEADER

#include "tests/support/allocation_counter.hpp"

#include <cstdio>

#define CALL_INNER(model, function) model##_##function
#define CALL(model, function) CALL_INNER(model, function)

int main() {
  static CALL(MODEL, model) m;
  // The counter counts: a malloc here must be seen (else zero below would prove nothing).
  const long seen = allocations_during([] {
    void* volatile probe = std::malloc(64);  // volatile: not elided with its free
    std::free(probe);
  });
  if (seen != 1 || !counts_malloc) {
    std::fprintf(stderr, "the allocation counter does not count (%ld)\n", seen);
    return 1;
  }
  if (CALL(MODEL, initialize)(m) != 0) {
    std::fprintf(stderr, "initialize: %s: %s\n", m.fault_block, m.fault_message);
    return 1;
  }
  int status = 0;
  const long allocated = allocations_during([&] {
    for (int i = 0; i < 10000 && status == 0; ++i) status = CALL(MODEL, step)(m);
  });
  if (status != 0) {
    std::fprintf(stderr, "step: %s: %s\n", m.fault_block, m.fault_message);
    return 1;
  }
  std::printf("%ld allocations in 10^4 steps after initialize, to t = %.17g\n", allocated, m.time);
  return allocated == 0 ? 0 : 1;
}
