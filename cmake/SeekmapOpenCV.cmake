# OpenCV from Debian's per-module -dev packages (libopencv-core-dev,
# libopencv-imgproc-dev, libopencv-imgcodecs-dev, ...). Those ship headers
# and libraries but not OpenCVConfig.cmake (only the full libopencv-dev,
# which drags in every module, does), so the modules are imported here as
# seekmap::opencv_<module>. Only the modules the project uses are required.
find_path(SEEKMAP_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs flann features2d calib3d)
  find_library(SEEKMAP_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  add_library(seekmap::opencv_${module} UNKNOWN IMPORTED)
  set_target_properties(seekmap::opencv_${module} PROPERTIES
    IMPORTED_LOCATION ${SEEKMAP_OPENCV_${module}_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${SEEKMAP_OPENCV_INCLUDE_DIR})
endforeach()
set_property(TARGET seekmap::opencv_imgproc PROPERTY INTERFACE_LINK_LIBRARIES seekmap::opencv_core)
set_property(TARGET seekmap::opencv_imgcodecs PROPERTY INTERFACE_LINK_LIBRARIES seekmap::opencv_imgproc)
# features2d (SIFT, matchers) and calib3d (findHomography) for core/vision.
set_property(TARGET seekmap::opencv_flann PROPERTY INTERFACE_LINK_LIBRARIES seekmap::opencv_core)
set_property(TARGET seekmap::opencv_features2d PROPERTY INTERFACE_LINK_LIBRARIES
  seekmap::opencv_imgproc seekmap::opencv_flann)
set_property(TARGET seekmap::opencv_calib3d PROPERTY INTERFACE_LINK_LIBRARIES
  seekmap::opencv_features2d)
