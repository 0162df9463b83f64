# drivers/: adapters to the outside world behind lib's ports.

add_library(parapick_camera_driver STATIC camera/image_file.cpp)
target_include_directories(parapick_camera_driver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(parapick_camera_driver PUBLIC opencv_core PRIVATE opencv_imgcodecs opencv_imgproc)
parapick_target_defaults(parapick_camera_driver)
