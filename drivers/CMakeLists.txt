# drivers/: adapters to the outside world behind lib's ports.

add_library(parapick_camera_driver STATIC camera/image_file.cpp camera/v4l2_camera.cpp camera/recorded_camera.cpp
  camera/frame_grabber.cpp)
target_include_directories(parapick_camera_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_camera_driver PUBLIC opencv_core parapick_config Threads::Threads
  PRIVATE parapick_common opencv_imgcodecs opencv_imgproc opencv_videoio parapick_log fmt::fmt)
parapick_target_defaults(parapick_camera_driver)

add_library(parapick_fake_driver STATIC fake/fake_robot.cpp fake/sim_camera.cpp fake/mirror_robot.cpp)
target_include_directories(parapick_fake_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_fake_driver PUBLIC parapick_sim PRIVATE fmt::fmt)
parapick_target_defaults(parapick_fake_driver)

# Modbus TCP: the codec (pure, byte-exact) and the Asio client.
add_library(parapick_modbus STATIC modbus/codec.cpp modbus/client.cpp)
target_include_directories(parapick_modbus PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_modbus PUBLIC Boost::headers Threads::Threads PRIVATE fmt::fmt)
parapick_target_defaults(parapick_modbus)

# The HIWIN HRSS controller behind the Robot port.
add_library(parapick_hiwin_driver STATIC hiwin/register_codec.cpp hiwin/hiwin_robot.cpp)
target_include_directories(parapick_hiwin_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_hiwin_driver PUBLIC parapick_modbus parapick_config parapick_geometry
  PRIVATE parapick_log fmt::fmt)
parapick_target_defaults(parapick_hiwin_driver)

# A fake HRSS controller on loopback, for tests, benchmarks and parapick-fake-hiwin.
add_library(parapick_fake_hiwin STATIC fake/hiwin_controller.cpp)
target_include_directories(parapick_fake_hiwin PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_fake_hiwin PUBLIC parapick_config parapick_geometry
  PRIVATE parapick_hiwin_driver Boost::headers Threads::Threads fmt::fmt)
parapick_target_defaults(parapick_fake_hiwin)

# Record and replay: decorators around the ports, and today's sequencer on a recording.
add_library(parapick_record STATIC record/recorder.cpp record/replay.cpp record/snapshot.cpp)
target_include_directories(parapick_record PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_record PUBLIC parapick_cell parapick_config
  PRIVATE parapick_common parapick_camera_driver opencv_imgproc opencv_imgcodecs parapick_log fmt::fmt)
parapick_target_defaults(parapick_record)

# Running as a service: systemd's notify protocol.
add_library(parapick_systemd STATIC service/systemd_notify.cpp)
target_include_directories(parapick_systemd PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_systemd PRIVATE parapick_log)
parapick_target_defaults(parapick_systemd)

# Metrics for Prometheus: the Metrics port in a prometheus-cpp registry, and its pull exposer.
find_package(prometheus-cpp REQUIRED COMPONENTS core pull)
add_library(parapick_metrics_driver STATIC metrics/prometheus_metrics.cpp)
target_include_directories(parapick_metrics_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_metrics_driver PRIVATE prometheus-cpp::core prometheus-cpp::pull fmt::fmt)
parapick_target_defaults(parapick_metrics_driver)
