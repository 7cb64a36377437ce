// SPDX-License-Identifier: MIT
//
// How far apart the machine's two cores are right now: the round trip of one cache line between
// a thread on CPU 0 and one on CPU 1 (median of 9 runs of 100 000 hand-overs). On the shared VM it
// moves between about 90 ns and 300 ns from one hour to the next, and one garment's threads pay
// for it: its parts hand particles between cores every substep (docs/performance.md). The
// threads script prints it beside each round.
//
// Not built by CMake: g++ -std=c++17 -O2 -pthread benchmarks/probes/core_round_trip.cpp -o /tmp/core_round_trip
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

void pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

double round_trip_ns(int hand_overs) {
  alignas(64) std::atomic<int> turn{0};
  std::thread other([&] {
    pin_to(1);
    for (int i = 0; i < hand_overs; ++i) {
      while (turn.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      turn.store(2 * i + 2, std::memory_order_release);
    }
  });
  pin_to(0);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < hand_overs; ++i) {
    turn.store(2 * i + 1, std::memory_order_release);
    while (turn.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const auto end = std::chrono::steady_clock::now();
  other.join();
  return std::chrono::duration<double, std::nano>(end - start).count() / hand_overs;
}

}  // namespace

int main() {
  std::vector<double> runs;
  for (int r = 0; r < 9; ++r) runs.push_back(round_trip_ns(100000));
  std::nth_element(runs.begin(), runs.begin() + 4, runs.end());
  std::printf("core round trip: %.0f ns (CPU 0 <-> CPU 1, median of 9)\n", runs[4]);
}
