// kernels::atan2's restricted domains against its general path, avx2 (see atan2_domains.inc).
#define GIMBAL_CHECK_ARCH xsimd::fma3<xsimd::avx2>
#define GIMBAL_CHECK_NAME atan2_domain_mismatches_avx2
#include "atan2_domains.inc"
