# Experiments over the libraries: sweeps of training runs, their reports, and
# the video compositor. The command line calls into it.
add_library(relnav_experiments sweep.cpp report.cpp video.cpp attention.cpp record.cpp play_3d.cpp scripted_eval.cpp)
target_include_directories(relnav_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_experiments
  PUBLIC relnav_policy opencv_core opencv_imgcodecs opencv_videoio
  PRIVATE opencv_imgproc relnav_warnings)
target_precompile_headers(relnav_experiments PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
