// Links the installed runtime and asks it what the CPU can do: proves headers, libraries and
// the CMake config of an installed ffvo work from another project.
#include <cstdio>

#include "ffvo/runtime/cpu.h"
#include "ffvo/runtime/thread_pool.h"

int main() {
  ffvo::ThreadPool pool(2);
  long sum = 0;
  pool.parallel_for(4, [&](int64_t t, int) { __atomic_add_fetch(&sum, long(t), __ATOMIC_RELAXED); });
  std::printf("consumer: isa %s, sum %ld\n", ffvo::isa_name(ffvo::detected_isa()), sum);
  return sum == 6 ? 0 : 1;
}
