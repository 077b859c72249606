/* variant.c - the name of the ISA this copy of the SIMD code was compiled
 * for. Built once per ISA in the dispatching build like every object that
 * includes simd.h, so the copy that answers is the copy in use: --version
 * and --stats name what runs, not what was asked for. */
#include "simd.h"

const char *simd_variant_name(void);
const char *simd_variant_name(void) { return GLINT_SIMD_NAME; }
