// kernels::atan2's restricted domains against its general path, avx512 (see atan2_domains.inc).
#define GIMBAL_CHECK_ARCH xsimd::avx512bw
#define GIMBAL_CHECK_NAME atan2_domain_mismatches_avx512
#include "atan2_domains.inc"
