// The pose-distribution stage compiled once for the shapes of shape/ (estimate.hpp declares these
// instantiations extern, so the library's users do not recompile them in every translation unit).
#include "ugrasp/estimate/estimate.hpp"

namespace ugrasp::estimate::detail {

#define UGRASP_ESTIMATE_IN_FRAME(S)                                                           \
  template void estimate_in_frame<S>(const S&, std::vector<Vec3>, const Vec3&,                \
                                     const EstimateOptions&, const ProgressFunction&,         \
                                     PoseEstimate&);                                          \
  template void estimate_in_frame<CentredShape<S>>(const CentredShape<S>&, std::vector<Vec3>, \
                                                   const Vec3&, const EstimateOptions&,       \
                                                   const ProgressFunction&, PoseEstimate&);
UGRASP_ESTIMATE_IN_FRAME(Box)
UGRASP_ESTIMATE_IN_FRAME(Cylinder)
UGRASP_ESTIMATE_IN_FRAME(Sphere)
UGRASP_ESTIMATE_IN_FRAME(TriangleMesh)
#undef UGRASP_ESTIMATE_IN_FRAME

}  // namespace ugrasp::estimate::detail
