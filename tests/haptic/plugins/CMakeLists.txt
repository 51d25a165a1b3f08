# Device plugins for the tests of haptic/plugin_device (haptic/include/haptic/device_plugin.h), built as
# shared libraries in build/lib: the simulated arm (also for `skullcut bench haptics --device
# plugin:build/lib/skullcut_sim_arm_plugin.so`) and one built for another interface version. Plain C,
# so that the header is checked to be C; only the entry points are exported.
foreach(plugin sim_arm wrong_version)
  add_library(skullcut_${plugin}_plugin MODULE ${CMAKE_CURRENT_SOURCE_DIR}/${plugin}_plugin.c)
  target_include_directories(skullcut_${plugin}_plugin PRIVATE ${CMAKE_SOURCE_DIR}/haptic/include)
  target_link_libraries(skullcut_${plugin}_plugin PRIVATE m skullcut_warnings)
  set_target_properties(skullcut_${plugin}_plugin PROPERTIES PREFIX "" C_STANDARD 11 C_STANDARD_REQUIRED ON
                        C_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
endforeach()
