# One libFuzzer target per reader: fuzz/fuzz_<name>.cpp defines LLVMFuzzerTestOneInput, with a
# seed corpus in fuzz/corpus/<name>/ and optionally a dictionary fuzz/<name>.dict.
#  * KEYRIG_BUILD_FUZZ=ON with clang: real libFuzzer binaries (`fuzz` preset).
#  * Otherwise (tests on): the same sources are linked with replay_main.cpp and each replays its
#    corpus as a ctest test, so the targets keep compiling and every past crash stays fixed.
file(GLOB KEYRIG_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS KEYRIG_FUZZ_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${stem})
  set(target keyrig_fuzz_${name})
  if(KEYRIG_BUILD_FUZZ)
    add_executable(${target} ${src})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  elseif(KEYRIG_BUILD_TESTS)
    add_executable(${target} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    add_test(NAME fuzz_replay_${name}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  else()
    continue()
  endif()
  target_link_libraries(${target} PRIVATE keyrig_core keyrig_io keyrig_warnings)
endforeach()
