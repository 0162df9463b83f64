# app/: the parapick executable. Thin: parse the command line, load files, wire, run.

add_executable(parapick main.cpp commands/render_command.cpp commands/detect_command.cpp commands/run_command.cpp
  commands/progress_sink.cpp)
target_link_libraries(parapick PRIVATE parapick_cell parapick_camera_driver parapick_fake_driver CLI11::CLI11 spdlog::spdlog fmt::fmt)
target_compile_definitions(parapick PRIVATE PARAPICK_VERSION="${PROJECT_VERSION}")
parapick_target_defaults(parapick)
install(TARGETS parapick RUNTIME DESTINATION bin)
