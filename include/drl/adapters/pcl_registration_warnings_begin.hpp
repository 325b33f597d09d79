// Included (deliberately without an include guard) right before a pcl/registration header,
// with drl/adapters/pcl_registration_warnings_end.hpp right after it.
//
// GCC 12 at -O2/-O3 reports false maybe-uninitialized (Eigen's JacobiSVD in PCL's NDT step) and
// array-bounds (SSE loads of Eigen 3-vectors in Eigen::umeyama, which PCL's SVD estimator
// instantiates, and in PCL's LLS estimators) warnings once PCL's template code is compiled into
// the including translation unit: PCL's and Eigen's code, not ours to fix. A pragma only covers
// source lines after it, and GCC places some of these warnings in Eigen's own headers, so under
// -Werror the drl headers wrapping PCL registration (pcl_icp.hpp, pcl_gicp.hpp, pcl_ndt.hpp)
// must be included before any other header that includes Eigen.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif
