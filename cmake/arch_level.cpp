// Prints the highest x86-64 micro-architecture level this machine runs (x86-64-v4: AVX-512,
// x86-64-v3: AVX2 and FMA, ...), for CMakeLists.txt's SHADERCONF_ARCH=auto. GCC's
// __builtin_cpu_supports also checks that the OS saves the vector registers (XCR0).
#include <cstdio>

int main() {
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) std::puts("x86-64-v4");
  else if (__builtin_cpu_supports("x86-64-v3")) std::puts("x86-64-v3");
  else if (__builtin_cpu_supports("x86-64-v2")) std::puts("x86-64-v2");
  else std::puts("x86-64");
#endif
  return 0;
}
