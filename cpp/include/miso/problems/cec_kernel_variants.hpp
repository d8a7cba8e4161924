// The definitions of the vectorised CEC kernels, one variant per instruction set: cec_kernels.hpp
// compiled under a target pragma for each. cec_common.hpp includes this file (header-only use);
// a build that defines MISO_CEC_KERNELS_EXTERN includes it in one source file of its own instead
// (the Python module does: its kernels are then compiled apart from the rest of the module, as a
// small program compiles them, whatever link-time optimisation does to the rest).
#pragma once

#include "miso/problems/cec_common.hpp"

#if defined(MISO_CEC_KERNELS_EXTERN)
#define MISO_CEC_ENTRY
#else
#define MISO_CEC_ENTRY inline
#endif

#define MISO_CEC_ISA generic
#define MISO_CEC_ISA_LEVEL 0
#include "miso/problems/cec_kernels.hpp"
#undef MISO_CEC_ISA
#undef MISO_CEC_ISA_LEVEL

#if defined(MISO_CEC_X86_KERNELS)
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#endif
#define MISO_CEC_ISA avx2
#define MISO_CEC_ISA_LEVEL 1
#include "miso/problems/cec_kernels.hpp"
#undef MISO_CEC_ISA
#undef MISO_CEC_ISA_LEVEL
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx2,fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx2,fma")
#endif
#define MISO_CEC_ISA avx512
#define MISO_CEC_ISA_LEVEL 2
#include "miso/problems/cec_kernels.hpp"
#undef MISO_CEC_ISA
#undef MISO_CEC_ISA_LEVEL
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#endif

#undef MISO_CEC_ENTRY
