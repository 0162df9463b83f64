# Benchmarks: figures, not assertions. Results and the commands that made them are in RESULTS.md.
find_package(benchmark REQUIRED)

add_executable(parapick_bench detection_bench.cpp)
target_link_libraries(parapick_bench PRIVATE parapick_test_support parapick_vision benchmark::benchmark)
parapick_target_defaults(parapick_bench)

add_executable(parapick_accuracy accuracy_table.cpp plain_pipeline.cpp)
target_link_libraries(parapick_accuracy PRIVATE parapick_test_support parapick_vision opencv_imgproc fmt::fmt)
parapick_target_defaults(parapick_accuracy)

add_executable(parapick_alignment_bench alignment_bench.cpp)
target_link_libraries(parapick_alignment_bench PRIVATE parapick_test_support parapick_control parapick_cell fmt::fmt)
target_compile_definitions(parapick_alignment_bench PRIVATE PARAPICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
parapick_target_defaults(parapick_alignment_bench)

add_executable(parapick_modbus_bench modbus_bench.cpp)
target_link_libraries(parapick_modbus_bench PRIVATE parapick_hiwin_driver parapick_fake_hiwin fmt::fmt)
target_compile_definitions(parapick_modbus_bench PRIVATE PARAPICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
parapick_target_defaults(parapick_modbus_bench)
