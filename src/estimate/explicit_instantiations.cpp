// The pose-distribution stage compiled once for the shapes of shape/ (estimate.hpp declares these
// instantiations extern, so the library's users do not recompile them in every translation unit).
#include "ugrasp/estimate/estimate.hpp"

namespace ugrasp::estimate {

UGRASP_ESTIMATE_INSTANTIATIONS()

}  // namespace ugrasp::estimate
