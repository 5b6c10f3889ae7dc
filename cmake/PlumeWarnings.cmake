# SPDX-License-Identifier: MIT
# plume::warnings: the warning set every Plume target links against.
add_library(plume_warnings INTERFACE)
add_library(plume::warnings ALIAS plume_warnings)
target_compile_options(plume_warnings INTERFACE
  $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wformat=2
    -Wimplicit-fallthrough -Wno-missing-field-initializers>)
if(PLUME_WERROR)
  target_compile_options(plume_warnings INTERFACE -Werror)
endif()
