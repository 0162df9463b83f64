# lib/config: every file format (cell, job, scene, samples, recording, state, corrections) and the
# plain structs they fill. The only part of lib/ that links yaml-cpp; nothing here includes
# lib/cell or lib/service.
add_library(parapick_config STATIC
  config_error.cpp
  yaml_access.cpp
  yaml_sections.cpp
  cell_file.cpp
  cell_file_edit.cpp
  samples_file.cpp
  recording_file.cpp
  state_file.cpp
  corrections_file.cpp
  hiwin_section.cpp
  job_file.cpp
  scene_file.cpp
  recovery_policy.cpp)
target_link_libraries(parapick_config PUBLIC parapick_vision parapick_sim parapick_control parapick_geometry parapick_common
  PRIVATE yaml-cpp fmt::fmt opencv_imgproc)
parapick_target_defaults(parapick_config)
