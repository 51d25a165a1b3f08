# engine: the mesh core, file formats, CT volumes and isosurfacing, spatial queries.
# Knows nothing of cut/, haptic/ or app/. One concept per header in include/engine/, one source each.
file(GLOB SKULLCUT_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(skullcut_engine STATIC ${SKULLCUT_ENGINE_SOURCES})
add_library(skullcut::engine ALIAS skullcut_engine)
target_include_directories(skullcut_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skullcut_engine
  PUBLIC skullcut::glm Threads::Threads
  PRIVATE skullcut_warnings skullcut::tinygltf skullcut::json skullcut::gdcm skullcut::osmesa
          skullcut::meshoptimizer ZLIB::ZLIB)
target_compile_definitions(skullcut_engine PRIVATE SKULLCUT_ASSETS_DIR="${SKULLCUT_ASSETS_DIR}"
                           SKULLCUT_CGAL_DATA_TARBALL="${SKULLCUT_CGAL_DATA_TARBALL}")
