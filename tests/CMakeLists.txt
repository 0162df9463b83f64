find_package(GTest REQUIRED)
include(GoogleTest)

add_library(parapick_test_support STATIC support/views.cpp)
target_link_libraries(parapick_test_support PUBLIC parapick_sim)
parapick_target_defaults(parapick_test_support)

# One precompiled header for every test executable (they share their flags): GoogleTest and gmock,
# Eigen, OpenCV's core, parsed once instead of in each of the 30 files.
add_executable(parapick_test_pch support/pch_main.cpp)
target_link_libraries(parapick_test_pch PRIVATE parapick_test_support parapick_config parapick_cell GTest::gtest_main GTest::gmock)
target_compile_definitions(parapick_test_pch PRIVATE PARAPICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
parapick_target_defaults(parapick_test_pch)
parapick_precompile(parapick_test_pch <gtest/gtest.h> <gmock/gmock.h>)

# One executable per part of lib/, named after it or after its one source. Tests labelled "long" are the exhaustive grids:
# still run by CI (scripts/test.sh), skipped with `ctest -LE long` while iterating. "unit-threads"
# marks the multi-threaded parts: scripts/test.sh runs them under ThreadSanitizer (-L threads), and
# `-L unit` still selects them (labels are matched as regular expressions).
#
# INTEGRATION marks the tests of several parts together (tests/integration/: whole jobs against the
# simulated cell, the HIWIN driver against the fake controller, record and replay, the pymodbus
# peer, the Monte Carlo): "-integration" appended to their label, so every selection by "unit",
# "threads" or "long" still runs them, and `ctest -LE integration` leaves them out.
#
# PARAPICK_TEST_PER_CASE (default ON): one ctest test per GoogleTest case, found by running the
# executable after its link, so a failure is named by its case. OFF (the sanitizer stages of
# scripts/test.sh): one ctest test per executable, or per shard of it (SHARDS n: GoogleTest's own
# sharding, a case in every n-th), every case still run once. Under AddressSanitizer a process
# costs 0.3-0.45 s to start and list its cases; 278 of the 384 cases took under a second, 138 s in
# all, where their executables run whole in 0.4-0.7 s each, and the listing after each link is
# gone too. COST (seconds, whole, under ASan) orders the first run of a fresh clone, longest first.
option(PARAPICK_TEST_PER_CASE "One ctest test per GoogleTest case (OFF: one per executable or shard)" ON)
function(parapick_unit_test name)
  cmake_parse_arguments(T "INTEGRATION" "LABEL;SHARDS;COST" "" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  if(T_INTEGRATION)
    # One label (gtest_discover_tests passes a list on as separate words): "unit-integration",
    # "unit-threads-integration", "long-integration", matched by each part as a regex.
    set(T_LABEL "${T_LABEL}-integration")
  endif()
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE parapick_test_support parapick_config parapick_cell GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE PARAPICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  parapick_target_defaults(${name})
  if(PARAPICK_PCH)
    target_precompile_headers(${name} REUSE_FROM parapick_test_pch)
  endif()
  if(PARAPICK_TEST_PER_CASE)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABEL}")
    return()
  endif()
  if(NOT T_SHARDS)
    set(T_SHARDS 1)
  endif()
  if(NOT T_COST)
    set(T_COST 1)
  endif()
  math(EXPR cost "${T_COST} / ${T_SHARDS} + 1")
  math(EXPR last "${T_SHARDS} - 1")
  foreach(i RANGE ${last})
    set(test ${name})
    if(T_SHARDS GREATER 1)
      math(EXPR n "${i} + 1")
      set(test ${name}_shard${n}of${T_SHARDS})
    endif()
    add_test(NAME ${test} COMMAND ${name})
    set_tests_properties(${test} PROPERTIES LABELS "${T_LABEL}" COST ${cost}
                         ENVIRONMENT "GTEST_TOTAL_SHARDS=${T_SHARDS};GTEST_SHARD_INDEX=${i}")
  endforeach()
endfunction()

parapick_unit_test(geometry_test unit/geometry_test.cpp)
parapick_unit_test(common_test unit/json_test.cpp unit/address_test.cpp unit/file_io_test.cpp
  unit/time_test.cpp unit/log_test.cpp)
target_link_libraries(common_test PRIVATE parapick_log)
parapick_unit_test(vision_test
  unit/camera_model_test.cpp
  unit/marker_spec_test.cpp
  unit/marker_pose_test.cpp
  unit/response_test.cpp SHARDS 2 COST 26)
parapick_unit_test(detector_test unit/detector_test.cpp unit/bordered_marker_test.cpp SHARDS 2 COST 24)
parapick_unit_test(detector_long_test unit/detector_grid_long_test.cpp unit/detector_yaw_long_test.cpp LABEL long)
parapick_unit_test(renderer_test unit/renderer_test.cpp COST 8)
parapick_unit_test(config_test unit/config_test.cpp)
parapick_unit_test(service_test unit/service_test.cpp)
target_link_libraries(service_test PRIVATE parapick_service)
parapick_unit_test(motion_guard_test unit/motion_guard_test.cpp)
# The metrics: events and robot calls into the Prometheus registry, read back from its text
# exposition (no port); the example dashboard's names against it.
parapick_unit_test(metrics_test unit/metrics_test.cpp)
target_link_libraries(metrics_test PRIVATE parapick_metrics_driver)
parapick_unit_test(control_test unit/alignment_test.cpp unit/learned_correction_test.cpp unit/placement_offset_test.cpp)
target_link_libraries(control_test PRIVATE parapick_control)
parapick_unit_test(sequencer_test integration/sequencer_test.cpp integration/placement_test.cpp INTEGRATION SHARDS 6 COST 200)
target_link_libraries(sequencer_test PRIVATE parapick_fake_driver)
parapick_unit_test(fake_cell_test integration/fake_cell_test.cpp INTEGRATION COST 5)
target_link_libraries(fake_cell_test PRIVATE parapick_fake_driver)
parapick_unit_test(modbus_codec_test unit/modbus_codec_test.cpp)
target_link_libraries(modbus_codec_test PRIVATE parapick_modbus)
parapick_unit_test(monte_carlo_long_test integration/monte_carlo_long_test.cpp LABEL long INTEGRATION)
target_link_libraries(monte_carlo_long_test PRIVATE parapick_control)
target_link_libraries(renderer_test PRIVATE opencv_imgproc opencv_imgcodecs)
parapick_checked_copy(renderer_test lib/sim/renderer.cpp)  # the renderer's own tests check it under ASan

# The CLI as a user runs it: real files in a temporary directory, exit codes and messages.
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:parapick> ${PROJECT_SOURCE_DIR})
# COST: the longest first, so that two runners finish together (a fresh clone has no timings yet).
# Label "release": scripts/test.sh runs it with the release build only. Most of its time is dry
# runs (193 s under ASan, 60 s in release), whose code the sequencer's and the simulated cell's
# tests run under ASan. So do robot_cli, systemd_unit and review: the sanitizer stage builds no
# program, only the unit tests (the app's compile under ASan was over two minutes of the 20).
set_tests_properties(cli PROPERTIES LABELS "cli;release" TIMEOUT 900 COST 200)
parapick_unit_test(modbus_client_test unit/modbus_client_test.cpp LABEL unit-threads)
target_link_libraries(modbus_client_test PRIVATE parapick_modbus parapick_fake_hiwin parapick_hiwin_driver)
parapick_unit_test(hiwin_robot_test unit/hiwin_robot_test.cpp LABEL unit-threads COST 5)
target_link_libraries(hiwin_robot_test PRIVATE parapick_hiwin_driver parapick_fake_hiwin)
parapick_unit_test(hiwin_cell_test integration/hiwin_cell_test.cpp LABEL unit-threads INTEGRATION COST 16)
target_link_libraries(hiwin_cell_test PRIVATE parapick_fake_driver parapick_hiwin_driver parapick_fake_hiwin)
# Against Debian's python3-pymodbus (scripts/install-deps.sh installs it).
parapick_unit_test(pymodbus_peer_test integration/pymodbus_peer_test.cpp INTEGRATION)
target_link_libraries(pymodbus_peer_test PRIVATE parapick_hiwin_driver)
add_test(NAME robot_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/robot_cli_test.sh $<TARGET_FILE:parapick>
  $<TARGET_FILE:parapick-fake-hiwin> ${PROJECT_SOURCE_DIR})
set_tests_properties(robot_cli PROPERTIES LABELS "cli;release" TIMEOUT 600 COST 60)
parapick_unit_test(calibration_test unit/calibration_test.cpp SHARDS 2 COST 27)
target_link_libraries(calibration_test PRIVATE parapick_calib)
parapick_unit_test(record_replay_test integration/record_replay_test.cpp INTEGRATION SHARDS 2 COST 35)
target_link_libraries(record_replay_test PRIVATE parapick_record parapick_fake_driver)
parapick_unit_test(camera_driver_test unit/camera_driver_test.cpp)
target_link_libraries(camera_driver_test PRIVATE parapick_camera_driver opencv_imgcodecs opencv_videoio fmt::fmt)
parapick_unit_test(frame_grabber_test unit/frame_grabber_test.cpp LABEL unit-threads)
target_link_libraries(frame_grabber_test PRIVATE parapick_camera_driver)

# The daemon under a harness playing systemd and an operator; the unit file and the install layout.
# Label "daemon": scripts/test.sh runs these under ThreadSanitizer rather than ASan (the daemon is
# where the threads are: the io loop, the job's worker, the frame grabber, the link's recovery).
# serve_restarts (kills, restarts, what the state directory keeps) is not labelled "threads": its
# daemons run the same threads as serve_basic's, a process at a time, and under ThreadSanitizer it
# took 256 s of the test command's 20 minutes for no thread it alone starts.
foreach(part basic restarts)
  add_test(NAME serve_${part} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/daemon/serve_test.py $<TARGET_FILE:parapick>
                                      ${PROJECT_SOURCE_DIR} ${part})
endforeach()
# serve_basic, daemon_safety and daemon_control run under ThreadSanitizer only ("threads"), where
# their daemons' threads are checked; serve_restarts with the release build ("release").
set_tests_properties(serve_basic PROPERTIES LABELS "cli;daemon;threads" TIMEOUT 900 COST 200)
set_tests_properties(serve_restarts PROPERTIES LABELS "cli;daemon;release" TIMEOUT 900 COST 200)
# A real Prometheus (Debian's) scrapes serve's metrics through a demo job; its answers must equal
# the run's own record. Fails under CI=true when the server cannot start, else skipped (77).
add_test(NAME serve_prometheus COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/daemon/prometheus_test.py
                                       $<TARGET_FILE:parapick> ${PROJECT_SOURCE_DIR})
set_tests_properties(serve_prometheus PROPERTIES LABELS "cli;daemon;release" TIMEOUT 180 COST 60
                                                 SKIP_RETURN_CODE 77)
# Stop, abort and restart as fault injection: the daemon, the HIWIN driver and a fake controller
# process whose command log is what reached the wire.
add_test(NAME daemon_safety COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/daemon/safety_test.py $<TARGET_FILE:parapick> ${PROJECT_SOURCE_DIR})
set_tests_properties(daemon_safety PROPERTIES LABELS "cli;safety;daemon;threads" TIMEOUT 900 COST 300)
# The control socket under a flood and exhausted descriptors, the strict protocol, one daemon per state directory.
add_test(NAME daemon_control COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/daemon/control_test.py $<TARGET_FILE:parapick> ${PROJECT_SOURCE_DIR})
set_tests_properties(daemon_control PROPERTIES LABELS "cli;daemon;threads" TIMEOUT 300)
add_test(NAME systemd_unit COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd/unit_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(systemd_unit PROPERTIES LABELS "cli;release" TIMEOUT 300)

# The shift review: the library on known and damaged logs; then the whole path from a dry run with
# injected failures to the HTML report in headless Chromium.
parapick_unit_test(review_test unit/review_test.cpp unit/plot_axes_test.cpp LABEL unit-threads)
target_link_libraries(review_test PRIVATE parapick_review fmt::fmt)
add_test(NAME review COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/review/review_test.py $<TARGET_FILE:parapick> ${PROJECT_SOURCE_DIR})
set_tests_properties(review PROPERTIES LABELS "cli;release" TIMEOUT 900 COST 50)
# The unit's sandbox rebuilt by hand (no systemd as PID 1 in CI): the daemon must still run in it.
add_test(NAME systemd_hardening COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/systemd/hardening_test.sh $<TARGET_FILE:parapick> ${PROJECT_SOURCE_DIR})
set_tests_properties(systemd_hardening PROPERTIES LABELS "cli;sandbox" TIMEOUT 300)
