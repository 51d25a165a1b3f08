# haptic: device layer, servo loop, contact and collision forces. Depends on engine only.
file(GLOB SKULLCUT_HAPTIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(SKULLCUT_HAPTIC_SOURCES)
  add_library(skullcut_haptic STATIC ${SKULLCUT_HAPTIC_SOURCES})
  target_include_directories(skullcut_haptic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(skullcut_haptic PUBLIC skullcut::engine PRIVATE skullcut_warnings skullcut::hidapi ${CMAKE_DL_LIBS})
else()
  add_library(skullcut_haptic INTERFACE)
  target_link_libraries(skullcut_haptic INTERFACE skullcut::engine)
endif()
add_library(skullcut::haptic ALIAS skullcut_haptic)

# The example device plugin for a 3D Systems Touch (docs/haptics.md), built only where OpenHaptics is
# installed (its HD/hd.h and libHD); `--device plugin:build/lib/skullcut_touch_plugin.so` loads it.
find_path(SKULLCUT_OPENHAPTICS_INCLUDE_DIR HD/hd.h)
find_library(SKULLCUT_OPENHAPTICS_HD_LIBRARY HD)
if(SKULLCUT_OPENHAPTICS_INCLUDE_DIR AND SKULLCUT_OPENHAPTICS_HD_LIBRARY)
  add_library(skullcut_touch_plugin MODULE ${CMAKE_CURRENT_SOURCE_DIR}/plugins/openhaptics_touch.c)
  target_include_directories(skullcut_touch_plugin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                             ${SKULLCUT_OPENHAPTICS_INCLUDE_DIR})
  target_link_libraries(skullcut_touch_plugin PRIVATE ${SKULLCUT_OPENHAPTICS_HD_LIBRARY} m)
  set_target_properties(skullcut_touch_plugin PROPERTIES PREFIX "" C_STANDARD 11 C_VISIBILITY_PRESET hidden
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
endif()
