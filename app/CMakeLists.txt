# app/: the parapick executable. Thin: parse the command line, load files, wire, run.

# The demo cell and job, embedded so that `parapick run` with no job runs the demo anywhere.
file(READ ${PROJECT_SOURCE_DIR}/config/cell.yaml PARAPICK_DEMO_CELL)
file(READ ${PROJECT_SOURCE_DIR}/config/jobs/demo.yaml PARAPICK_DEMO_JOB)
configure_file(embedded/demo_config.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/app/embedded/demo_config.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/config/cell.yaml ${PROJECT_SOURCE_DIR}/config/jobs/demo.yaml)

add_executable(parapick main.cpp commands/render_command.cpp commands/detect_command.cpp commands/run_command.cpp
  commands/console_progress.cpp commands/robot_command.cpp
  commands/calibrate_command.cpp commands/replay_command.cpp commands/command_guard.cpp
  commands/cell_wiring.cpp commands/metrics_setup.cpp commands/abort_on_signal.cpp commands/event_logging.cpp commands/review_command.cpp commands/check_command.cpp commands/serve_command.cpp daemon/daemon.cpp daemon/run_progress.cpp daemon/control_server.cpp daemon/instance_lock.cpp)
target_link_libraries(parapick PRIVATE parapick_config parapick_cell parapick_service parapick_review parapick_camera_driver
  parapick_fake_driver parapick_hiwin_driver parapick_calib parapick_record parapick_systemd parapick_log parapick_metrics_driver CLI11::CLI11 spdlog::spdlog fmt::fmt)
target_compile_definitions(parapick PRIVATE PARAPICK_VERSION="${PROJECT_VERSION}")
target_include_directories(parapick PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
parapick_target_defaults(parapick)
install(TARGETS parapick RUNTIME DESTINATION bin)

add_executable(parapick-fake-hiwin fake_hiwin/main.cpp)
target_link_libraries(parapick-fake-hiwin PRIVATE parapick_fake_hiwin parapick_config CLI11::CLI11 fmt::fmt)
parapick_target_defaults(parapick-fake-hiwin)
install(TARGETS parapick-fake-hiwin RUNTIME DESTINATION bin)
