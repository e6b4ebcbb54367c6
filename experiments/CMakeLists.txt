# Experiments over the libraries: sweeps of training runs (the sweep file, its
# Slurm scripts, the local runner), their reports (runs, statistics, tables,
# a writer per format), and the video compositor. The command line calls into it.
add_library(relnav_experiments
  sweep_file.cpp slurm_script.cpp sweep.cpp
  report_runs.cpp report_stats.cpp report_tables.cpp report_csv.cpp report_markdown.cpp report_html.cpp
  report_plot.cpp report_time.cpp report.cpp
  video.cpp decision.cpp attention.cpp record.cpp play_3d.cpp scripted_eval.cpp)
target_include_directories(relnav_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_experiments
  PUBLIC relnav_policy relnav_io opencv_core opencv_imgcodecs opencv_videoio
  PRIVATE opencv_imgproc relnav_warnings)
target_precompile_headers(relnav_experiments PRIVATE ${PROJECT_SOURCE_DIR}/policy/pch.h)
