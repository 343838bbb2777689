#pragma once
// Whether the AVX2 kernels (hull strips, strip wave sweep) run. They are compiled for AVX2 only
// and chosen at run time when the CPU has it; the scalar fallbacks give the same numbers bit for
// bit. Tests switch the kernels off to compare both paths on one machine, and the environment
// variable WAVECAT_NO_AVX2 (any value) switches them off for a whole run: valgrind 3.19 stops on
// some AVX2 instructions ("unhandled instruction bytes"), so memcheck runs need the fallback.
#include <atomic>
#include <cstdlib>

namespace wavecat::simd {

inline std::atomic<bool>& avx2_flag() {
  static std::atomic<bool> flag{__builtin_cpu_supports("avx2") != 0 &&
                                std::getenv("WAVECAT_NO_AVX2") == nullptr};
  return flag;
}
/// True when the AVX2 kernels are used.
inline bool avx2() { return avx2_flag().load(std::memory_order_relaxed); }
/// Tests only: false forces the scalar paths; true restores them where the CPU has AVX2.
inline void enable_avx2(bool on) {
  avx2_flag().store(on && __builtin_cpu_supports("avx2") != 0, std::memory_order_relaxed);
}

}  // namespace wavecat::simd
