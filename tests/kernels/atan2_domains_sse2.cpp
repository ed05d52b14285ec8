// kernels::atan2's restricted domains against its general path, sse2 (see atan2_domains.inc).
#define GIMBAL_CHECK_ARCH xsimd::sse2
#define GIMBAL_CHECK_NAME atan2_domain_mismatches_sse2
#include "atan2_domains.inc"
