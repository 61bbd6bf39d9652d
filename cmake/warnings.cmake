# Warnings live on an INTERFACE target that our own targets link PRIVATE, so they never
# leak into a parent project.
add_library(keyrig_warnings INTERFACE)
target_compile_options(keyrig_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wno-missing-field-initializers>
  $<$<BOOL:${KEYRIG_WERROR}>:-Werror>)
