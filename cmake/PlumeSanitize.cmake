# SPDX-License-Identifier: MIT
# PLUME_SANITIZE=address|undefined|thread instruments every Plume target.
if(PLUME_SANITIZE)
  if(NOT PLUME_SANITIZE MATCHES "^(address|undefined|thread)$")
    message(FATAL_ERROR "PLUME_SANITIZE must be address, undefined or thread, not '${PLUME_SANITIZE}'")
  endif()
  set(_flags -fsanitize=${PLUME_SANITIZE} -fno-omit-frame-pointer -g)
  if(PLUME_SANITIZE STREQUAL "undefined")
    list(APPEND _flags -fno-sanitize-recover=undefined)
  endif()
  add_compile_options(${_flags})
  add_link_options(-fsanitize=${PLUME_SANITIZE})
  message(STATUS "Plume: building with -fsanitize=${PLUME_SANITIZE}")
endif()
