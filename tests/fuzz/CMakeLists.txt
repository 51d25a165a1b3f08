# libFuzzer targets, one per mesh loader (tests/fuzz/<format>_fuzz.cpp); run them with scripts/fuzz.sh.
# The whole project is configured with clang in this mode:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DSKULLCUT_FUZZ=ON -DSKULLCUT_BUILD_TESTS=OFF \
#     -DSKULLCUT_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
# The loaders are compiled a second time here, instrumented (coverage for libFuzzer, ASan, UBSan), into their own
# static library, so the regular engine library and its flags stay untouched.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SKULLCUT_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++ "
                      "(apt-get install clang)")
endif()

set(SKULLCUT_FUZZ_SANITIZERS address,undefined)
set(SKULLCUT_FUZZ_COMMON_FLAGS -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

file(GLOB SKULLCUT_FUZZ_IO_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/engine/src/mesh_io*.cpp)
add_library(skullcut_io_fuzz STATIC ${SKULLCUT_FUZZ_IO_SOURCES} ${PROJECT_SOURCE_DIR}/engine/src/mesh.cpp
            ${PROJECT_SOURCE_DIR}/engine/src/file_write.cpp)
target_include_directories(skullcut_io_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/engine/include)
target_link_libraries(skullcut_io_fuzz PUBLIC skullcut::glm PRIVATE skullcut_warnings skullcut::tinygltf skullcut::json)
target_compile_options(skullcut_io_fuzz PRIVATE -fsanitize=fuzzer-no-link,${SKULLCUT_FUZZ_SANITIZERS}
                       ${SKULLCUT_FUZZ_COMMON_FLAGS})

foreach(format stl obj ply off gltf glb)
  add_executable(${format}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/${format}_fuzz.cpp)
  target_link_libraries(${format}_fuzz PRIVATE skullcut_io_fuzz skullcut_warnings)
  target_compile_options(${format}_fuzz PRIVATE -fsanitize=fuzzer,${SKULLCUT_FUZZ_SANITIZERS}
                         ${SKULLCUT_FUZZ_COMMON_FLAGS})
  target_link_options(${format}_fuzz PRIVATE -fsanitize=fuzzer,${SKULLCUT_FUZZ_SANITIZERS})
endforeach()

# The CT volume readers' target (volume_fuzz.cpp, written with engine/src/volume_io.cpp): the same arrangement, an
# instrumented copy of the volume reader sources. Added only while those files exist.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/volume_fuzz.cpp AND EXISTS ${PROJECT_SOURCE_DIR}/engine/src/volume_io.cpp)
  set(SKULLCUT_FUZZ_VOLUME_SOURCES ${PROJECT_SOURCE_DIR}/engine/src/volume_io.cpp
      ${PROJECT_SOURCE_DIR}/engine/src/file_write.cpp)
  # readVolume() dispatches to the DICOM series reader (GDCM) and its slice stacking.
  foreach(extra volume.cpp dicom_file.cpp dicom_series.cpp dicom_volume.cpp slice_stack.cpp)
    if(EXISTS ${PROJECT_SOURCE_DIR}/engine/src/${extra})
      list(APPEND SKULLCUT_FUZZ_VOLUME_SOURCES ${PROJECT_SOURCE_DIR}/engine/src/${extra})
    endif()
  endforeach()
  add_library(skullcut_volume_fuzz STATIC ${SKULLCUT_FUZZ_VOLUME_SOURCES})
  target_include_directories(skullcut_volume_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/engine/include)
  target_link_libraries(skullcut_volume_fuzz PUBLIC skullcut::glm ZLIB::ZLIB skullcut::gdcm PRIVATE skullcut_warnings)
  target_compile_options(skullcut_volume_fuzz PRIVATE -fsanitize=fuzzer-no-link,${SKULLCUT_FUZZ_SANITIZERS}
                         ${SKULLCUT_FUZZ_COMMON_FLAGS})
  add_executable(volume_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/volume_fuzz.cpp)
  target_link_libraries(volume_fuzz PRIVATE skullcut_volume_fuzz skullcut_warnings)
  target_compile_options(volume_fuzz PRIVATE -fsanitize=fuzzer,${SKULLCUT_FUZZ_SANITIZERS} ${SKULLCUT_FUZZ_COMMON_FLAGS})
  target_link_options(volume_fuzz PRIVATE -fsanitize=fuzzer,${SKULLCUT_FUZZ_SANITIZERS})
endif()
