# keyrig_core: math, skeleton, keypoints, solve, skin — no file formats, no third-party parsers.
add_library(keyrig_core
  core/result.cpp
  math/types.cpp
  math/rotation.cpp
  skeleton/skeleton.cpp
  skeleton/pose.cpp
  skeleton/fk.cpp
  skeleton/animation.cpp
  skin/lbs.cpp
  keypoints/layouts.cpp
)
add_library(keyrig::core ALIAS keyrig_core)
target_include_directories(keyrig_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(keyrig_core PUBLIC cxx_std_20)
target_link_libraries(keyrig_core PUBLIC Eigen3::Eigen PRIVATE keyrig_warnings)

# keyrig_io: readers and writers; the only place that includes third-party parsers.
add_library(keyrig_io
  io/file.cpp
)
add_library(keyrig::io ALIAS keyrig_io)
target_link_libraries(keyrig_io PUBLIC keyrig_core PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json keyrig_warnings)
