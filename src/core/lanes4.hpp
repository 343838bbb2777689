#pragma once
// Four doubles per operation (GCC vector extensions): the helpers of the AVX2 kernels in
// hydro/hull_strips.cpp and waves/regular_wave.cpp. Include only in translation units built with
// -Wno-psabi (CMakeLists.txt): these functions are always inlined into target("avx2") kernels,
// so GCC's note that 32-byte vectors are passed differently without AVX concerns no real call.
namespace wavecat::lanes4 {

typedef double v4d __attribute__((vector_size(32)));
typedef long long v4l __attribute__((vector_size(32)));

__attribute__((always_inline)) inline v4d load(const double* p) {
  v4d v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
__attribute__((always_inline)) inline void store(double* p, v4d v) {
  __builtin_memcpy(p, &v, sizeof v);
}
__attribute__((always_inline)) inline v4d splat(double x) { return v4d{x, x, x, x}; }
/// mask ? a : b lane by lane (mask from a vector comparison).
__attribute__((always_inline)) inline v4d select(v4l mask, v4d a, v4d b) { return mask ? a : b; }
/// std::abs on four lanes: clears the sign bit (as std::abs does for -0 and NaN too).
__attribute__((always_inline)) inline v4d abs(v4d x) {
  constexpr long long m = 0x7fffffffffffffffLL;
  return (v4d)((v4l)x & v4l{m, m, m, m});
}

}  // namespace wavecat::lanes4
