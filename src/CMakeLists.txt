# keyrig_core: math, skeleton, keypoints, solve, skin, filter, eval — no file formats, no third-party parsers.
# keyrig_io: readers and writers; the only place that includes third-party parsers.
# keyrig_pipeline: end-to-end jobs behind the CLI sub-commands.
# keyrig_demo: the built-in character and clip used by `keyrig demo` and by tests.
# Sources are globbed per module folder so that the folder layout is the build description.
file(GLOB_RECURSE KEYRIG_CORE_SOURCES CONFIGURE_DEPENDS
  core/*.cpp math/*.cpp skeleton/*.cpp keypoints/*.cpp solve/*.cpp skin/*.cpp filter/*.cpp eval/*.cpp)
file(GLOB_RECURSE KEYRIG_IO_SOURCES CONFIGURE_DEPENDS io/*.cpp)
file(GLOB_RECURSE KEYRIG_PIPELINE_SOURCES CONFIGURE_DEPENDS pipeline/*.cpp)
file(GLOB_RECURSE KEYRIG_DEMO_SOURCES CONFIGURE_DEPENDS demo/*.cpp)

add_library(keyrig_core ${KEYRIG_CORE_SOURCES})
add_library(keyrig::core ALIAS keyrig_core)
target_include_directories(keyrig_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(keyrig_core PUBLIC cxx_std_20)
find_package(Threads REQUIRED)  # core/parallel.cpp (std::thread)
target_link_libraries(keyrig_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE keyrig_warnings)

add_library(keyrig_io ${KEYRIG_IO_SOURCES})
add_library(keyrig::io ALIAS keyrig_io)
target_include_directories(keyrig_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(keyrig_io PUBLIC keyrig_core
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json simdjson::simdjson keyrig_warnings)

# keyrig_pipeline: end-to-end jobs (map choice, solve, export) used by the CLI.
add_library(keyrig_pipeline ${KEYRIG_PIPELINE_SOURCES})
add_library(keyrig::pipeline ALIAS keyrig_pipeline)
target_link_libraries(keyrig_pipeline PUBLIC keyrig_core keyrig_io PRIVATE keyrig_warnings)

if(KEYRIG_DEMO_SOURCES)
  add_library(keyrig_demo ${KEYRIG_DEMO_SOURCES})
  add_library(keyrig::demo ALIAS keyrig_demo)
  target_include_directories(keyrig_demo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(keyrig_demo PUBLIC keyrig_core keyrig_io
    PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json keyrig_warnings)
endif()

# keyrig_render: offscreen pictures through Mesa's OSMesa (software OpenGL) and stb_image_write,
# kept out of keyrig_core so that the library does not depend on GL.
if(KEYRIG_BUILD_RENDER)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
  file(GLOB_RECURSE KEYRIG_RENDER_SOURCES CONFIGURE_DEPENDS render/*.cpp)
  add_library(keyrig_render ${KEYRIG_RENDER_SOURCES})
  add_library(keyrig::render ALIAS keyrig_render)
  target_link_libraries(keyrig_render PUBLIC keyrig_core PRIVATE keyrig_io PkgConfig::OSMESA PkgConfig::STB keyrig_warnings)
endif()
