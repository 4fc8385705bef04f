# Stereo: space-sweep dense stereo (000_a9c6031ef00979ae.txt section 3.1), points and elevation
# maps from its depth, the anytime budget, and the Middlebury check against StereoSGBM.
rovernav_module(stereo
  SOURCES space_sweep.cpp sweep_kernel.cpp plane_warp.cpp sub_plane.cpp hole_fill.cpp ground_fit.cpp points.cpp anytime.cpp middlebury.cpp
  PUBLIC_DEPS rovernav_geometry opencv_core Eigen3::Eigen
  PRIVATE_DEPS rovernav_core opencv_imgproc opencv_imgcodecs opencv_calib3d)
# The sweep's inner loops over planes are written for the vectoriser. No contraction into FMA:
# the AVX-512 clones (which imply FMA) must give the bits of the AVX2 and SSE2 ones.
set_source_files_properties(sweep_kernel.cpp plane_warp.cpp sub_plane.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=off")
