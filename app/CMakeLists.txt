# app: the `skullcut` executable. The only layer that knows GLFW and ImGui.
file(GLOB SKULLCUT_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(skullcut ${SKULLCUT_APP_SOURCES})
target_link_libraries(skullcut PRIVATE skullcut::engine skullcut::cut skullcut::haptic skullcut::json skullcut::glfw
                      skullcut::imgui
                      skullcut_warnings)
target_compile_definitions(skullcut PRIVATE SKULLCUT_CGAL_DATA_TARBALL_PATH="${SKULLCUT_CGAL_DATA_TARBALL}"
                           SKULLCUT_ASSETS_DIR="${SKULLCUT_ASSETS_DIR}"
                           SKULLCUT_THREE_JS="${CMAKE_BINARY_DIR}/tools/three.iife.min.js")
