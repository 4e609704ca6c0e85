#pragma once
// Process CPU time for the benchmarks: on a machine shared with other work, wall time
// overstates a multithreaded step's cost, and the process's CPU time per iteration divided by
// the thread count is what free cores would take.
#include <benchmark/benchmark.h>

#include <ctime>

namespace ss::bench {

// CPU time of the whole process (every thread) so far, milliseconds.
inline double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// Runs `body` once per benchmark iteration and reports the process CPU time per iteration as
// the counter cpu_ms.
template <class F>
void timed(benchmark::State& state, F&& body) {
  double cpu = 0;
  for (auto _ : state) {
    const double c0 = process_cpu_ms();
    body();
    cpu += process_cpu_ms() - c0;
  }
  state.counters["cpu_ms"] = cpu / static_cast<double>(state.iterations());
}

}  // namespace ss::bench
