// The CEC kernels of the Python module, compiled in this file alone (without link-time
// optimisation, see CMakeLists.txt): every variant's code is the vectorised code of
// cec_kernels.hpp for its ISA, as a small C++ program compiles it, whatever the module's other
// sources do to inlining. The rest of the module sees only declarations (MISO_CEC_KERNELS_EXTERN).
#include "miso/problems/cec_common.hpp"
#include "miso/problems/cec_kernel_variants.hpp"
