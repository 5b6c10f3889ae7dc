# SPDX-License-Identifier: MIT
# plume_render: GL raycaster, sphere impostors, headless EGL target and viewer UI (to come).
add_library(plume_render INTERFACE)
add_library(plume::render ALIAS plume_render)
target_link_libraries(plume_render INTERFACE plume::cache)
