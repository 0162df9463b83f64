# lib/: the hardware-free core. One target per part; dependencies point one way:
#   service -> config;  cell -> config -> control, sim -> vision -> geometry, common.
# ports/ is headers only: the interfaces that drivers/ implement. lib/config has a CMakeLists.txt
# of its own: it is the only part that links the YAML library.

# The one lib target that knows spdlog: named loggers for drivers/ and app/ (the core does not log).
add_library(parapick_log STATIC common/log.cpp)
target_include_directories(parapick_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_log PUBLIC spdlog::spdlog PRIVATE fmt::fmt)
parapick_target_defaults(parapick_log)

add_library(parapick_common STATIC
  common/json.cpp common/json_read.cpp common/address.cpp common/file_io.cpp common/time.cpp)
target_include_directories(parapick_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_common PUBLIC fmt::fmt)
parapick_target_defaults(parapick_common)

add_library(parapick_geometry STATIC geometry/pose.cpp geometry/hiwin_abc.cpp)
target_include_directories(parapick_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_geometry PUBLIC Eigen3::Eigen)
parapick_target_defaults(parapick_geometry)

add_library(parapick_vision STATIC
  vision/camera_model.cpp
  vision/response.cpp
  vision/marker_spec.cpp
  vision/marker_pose.cpp
  vision/detector.cpp
  vision/detector_segment.cpp
  vision/detector_sides.cpp
  vision/detector_ordering.cpp
  vision/report.cpp
  vision/overlay.cpp)
target_link_libraries(parapick_vision
  PUBLIC parapick_geometry parapick_common opencv_core
  PRIVATE opencv_imgproc opencv_calib3d fmt::fmt)
parapick_target_defaults(parapick_vision)
parapick_hot_code(parapick_vision SINGLE_THREADED vision/detector.cpp vision/detector_segment.cpp
  vision/detector_sides.cpp vision/detector_ordering.cpp vision/camera_model.cpp vision/response.cpp vision/marker_pose.cpp)

add_library(parapick_sim STATIC sim/scene.cpp sim/renderer.cpp sim/world.cpp)
target_link_libraries(parapick_sim PUBLIC parapick_vision PRIVATE opencv_imgproc opencv_imgcodecs)
parapick_target_defaults(parapick_sim)
parapick_hot_code(parapick_sim SINGLE_THREADED sim/renderer.cpp sim/scene.cpp FIXTURE sim/renderer.cpp)

add_subdirectory(config)

# The job run: the sequencer, its events and the event log, the motion guard, the simulated cell's
# set-up and the calibration check.
add_library(parapick_cell STATIC
  cell/calibration_check.cpp
  cell/events.cpp
  cell/event_log.cpp
  cell/motion_guard.cpp
  cell/sequencer.cpp
  cell/sim_cell.cpp
  cell/job_report_json.cpp
  cell/metrics_sink.cpp)
target_link_libraries(parapick_cell PUBLIC parapick_config parapick_vision parapick_sim parapick_control
  PRIVATE parapick_common fmt::fmt opencv_imgproc)
parapick_target_defaults(parapick_cell)

# Running as a service: what a restart makes of the state file (the resume plan), the health
# verdict behind the watchdog, the control socket's requests.
add_library(parapick_service STATIC service/run_state.cpp service/health.cpp service/control_request.cpp)
target_link_libraries(parapick_service PUBLIC parapick_config PRIVATE parapick_common fmt::fmt)
parapick_target_defaults(parapick_service)

add_library(parapick_control STATIC control/alignment.cpp control/learned_correction.cpp control/placement_offset.cpp)
target_link_libraries(parapick_control PUBLIC parapick_vision PRIVATE fmt::fmt)
parapick_target_defaults(parapick_control)

# Calibration: camera intrinsics and hand-eye, from chessboard views.
add_library(parapick_calib STATIC calib/chessboard.cpp calib/calibration.cpp calib/response_estimate.cpp)
target_link_libraries(parapick_calib PUBLIC parapick_vision opencv_core PRIVATE opencv_calib3d opencv_imgproc fmt::fmt)
if(TARGET opencv_aruco)  # OpenCV contrib (Debian: libopencv-contrib-dev): ChArUco boards
  target_link_libraries(parapick_calib PRIVATE opencv_aruco)
  target_compile_definitions(parapick_calib PRIVATE PARAPICK_HAVE_ARUCO)
endif()
parapick_target_defaults(parapick_calib)

# The shift review: event logs in, summary, JSON and an HTML report out.
add_library(parapick_review STATIC review/calendar.cpp review/reading.cpp review/statistics.cpp
  review/cells.cpp review/text_output.cpp review/json_output.cpp review/html_output.cpp
  review/html_cells.cpp review/html_parts.cpp review/plot_axes.cpp)
target_include_directories(parapick_review PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_review PUBLIC parapick_common PRIVATE fmt::fmt Threads::Threads)
parapick_target_defaults(parapick_review)
