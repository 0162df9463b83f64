# drivers/: adapters to the outside world behind lib's ports.

add_library(parapick_camera_driver STATIC camera/image_file.cpp)
target_include_directories(parapick_camera_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_camera_driver PUBLIC opencv_core PRIVATE opencv_imgcodecs opencv_imgproc)
parapick_target_defaults(parapick_camera_driver)

add_library(parapick_fake_driver STATIC fake/fake_robot.cpp fake/sim_camera.cpp)
target_include_directories(parapick_fake_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_fake_driver PUBLIC parapick_sim parapick_cell PRIVATE fmt::fmt)
parapick_target_defaults(parapick_fake_driver)

# Modbus TCP: the codec (pure, byte-exact); the Asio client comes with the HIWIN driver issue.
add_library(parapick_modbus STATIC modbus/codec.cpp)
target_include_directories(parapick_modbus PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_modbus PRIVATE fmt::fmt)
parapick_target_defaults(parapick_modbus)
