# cut: planar, contour and solid cuts. Depends on engine only; CGAL stays in its sources. Sources in src/ and
# its subfolders (plane/, contour/, common/) are picked up by the recursive glob.
file(GLOB_RECURSE SKULLCUT_CUT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(SKULLCUT_CUT_SOURCES)
  add_library(skullcut_cut STATIC ${SKULLCUT_CUT_SOURCES})
  target_include_directories(skullcut_cut PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(skullcut_cut PUBLIC skullcut::engine PRIVATE skullcut_warnings skullcut::cgal)
else()
  # Nothing here yet: an interface target so that app/ can already link the layer it will use.
  add_library(skullcut_cut INTERFACE)
  target_link_libraries(skullcut_cut INTERFACE skullcut::engine)
endif()
add_library(skullcut::cut ALIAS skullcut_cut)
