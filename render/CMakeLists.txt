# SPDX-License-Identifier: MIT
# plume_render: the GL raycaster (one renderer for the window and the headless path), the
# headless EGL context, scenes, colour maps, images. Only render/ includes GL, EGL and epoxy.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)  # static, with the glfw + opengl3 backends
find_package(glfw3 CONFIG REQUIRED)

set(_shaders ${PROJECT_SOURCE_DIR}/shaders/fullscreen.vert ${PROJECT_SOURCE_DIR}/shaders/volume.frag
  ${PROJECT_SOURCE_DIR}/shaders/arrow.vert ${PROJECT_SOURCE_DIR}/shaders/arrow.frag
  ${PROJECT_SOURCE_DIR}/shaders/spheres.vert ${PROJECT_SOURCE_DIR}/shaders/spheres.frag
  ${PROJECT_SOURCE_DIR}/shaders/points.vert ${PROJECT_SOURCE_DIR}/shaders/points.frag
  ${PROJECT_SOURCE_DIR}/shaders/compose.frag ${PROJECT_SOURCE_DIR}/shaders/sprites.vert
  ${PROJECT_SOURCE_DIR}/shaders/sprite_size.glsl ${PROJECT_SOURCE_DIR}/shaders/ray_bounds.vert
  ${PROJECT_SOURCE_DIR}/shaders/ray_bounds.frag)
string(JOIN "|" _shader_list ${_shaders})
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/Shaders.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/Shaders.cpp
    -DNAMESPACE=plume::render::shaders "-DINPUTS=${_shader_list}" "-DSYMBOLS=fullscreenVert|volumeFrag|arrowVert|arrowFrag|spheresVert|spheresFrag|pointsVert|pointsFrag|composeFrag|spritesVert|spriteSizeGlsl|rayBoundsVert|rayBoundsFrag"
    -P ${PROJECT_SOURCE_DIR}/cmake/PlumeEmbedText.cmake
  DEPENDS ${_shaders} ${PROJECT_SOURCE_DIR}/cmake/PlumeEmbedText.cmake
  COMMENT "Embedding shaders/" VERBATIM)

add_library(plume_render STATIC
  src/ArrowRenderer.cpp
  src/ColourMap.cpp
  src/ColourMapTexture.cpp
  src/Emphasis.cpp
  src/FrameRenderer.cpp
  src/GeometryTarget.cpp
  src/Headless.cpp
  src/Gl.cpp
  src/GlContext.cpp
  src/Image.cpp
  src/ImageDraw.cpp
  src/Legend.cpp
  src/OutputFile.cpp
  src/Overlays.cpp
  src/ParticleRenderer.cpp
  src/Products.cpp
  src/BrickParts.cpp
  src/RayBounds.cpp
  src/ReferenceRaycaster.cpp
  src/Scene.cpp
  src/ShaderPrograms.cpp
  src/VolumeTransfer.cpp
  src/Silhouettes.cpp
  src/View.cpp
  src/Viewer.cpp
  src/ViewerArrows.cpp
  src/ViewerCamera.cpp
  src/ViewerDraw.cpp
  src/ViewerPanels.cpp
  src/ViewerPlayer.cpp
  src/ViewerPreview.cpp
  src/ViewerQuery.cpp
  src/ViewerWindow.cpp
  src/VolumeRenderer.cpp
  src/VolumeResident.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/Shaders.cpp)
add_library(plume::render ALIAS plume_render)
target_include_directories(plume_render PUBLIC include PRIVATE src /usr/include/imgui/backends)
target_link_libraries(plume_render PUBLIC plume::cache
  PRIVATE PkgConfig::EPOXY PkgConfig::IMGUI glfw glm::glm nlohmann_json::nlohmann_json stb plume::warnings)
