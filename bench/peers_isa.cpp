// The instruction-set level the peers_*.cpp translation units were compiled for (data only, so
// that reading it runs no code built with those flags). common.cpp compares it with the CPU.
#include "peers.hpp"

namespace gimbal_bench::peers {

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && \
    defined(__AVX512CD__)
extern const int isa_level = 4;
#elif defined(__AVX2__) && defined(__FMA__) && defined(__BMI2__)
extern const int isa_level = 3;
#elif defined(__SSE4_2__) && defined(__POPCNT__)
extern const int isa_level = 2;
#else
extern const int isa_level = 1;
#endif

}  // namespace gimbal_bench::peers
