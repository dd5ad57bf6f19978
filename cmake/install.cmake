# install.cmake -- what cmake --install puts where (GNUInstallDirs):
#   include/umbra.h; lib/libumbra.so.0.1.0 (SONAME libumbra.so.0) and its
#   links, lib/libumbra.a; bin/umbra, bin/umbra_dicom_reader (the library
#   runs it to read DICOM) and bin/umbra_viewer with SDL2;
#   lib/pkgconfig/umbra.pc; lib/cmake/umbra/ (find_package(umbra) gives
#   umbra::umbra, the shared library).
# Both umbra.pc and the CMake package locate the prefix from their own
# place, so that an install with --prefix elsewhere works as it is.
include(CMakePackageConfigHelpers)

install(FILES include/umbra.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS umbra_shared EXPORT umbraTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS umbra ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(umbra_install_programs umbra_tool umbra_dicom_reader)
if(UMBRA_HAVE_SDL2)
  list(APPEND umbra_install_programs umbra_viewer)
endif()
install(TARGETS ${umbra_install_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# umbra.pc: -lumbra (the shared library; its dependencies are its own);
# with --static, Libs.private lists what libumbra.a needs.
set(umbra_pc_private "")
foreach(lib ${PNG_LIBRARY} ${ZLIB_LIBRARY} ${CJSON_LIBRARY} ${TEEM_LIBRARY} ${NIFTI_LIBRARY}
            ${ZNZ_LIBRARY} ${EXPAT_LIBRARY} ${TIFF_LIBRARY} ${DEFLATE_LIBRARY})
  get_filename_component(name "${lib}" NAME_WE)
  string(REGEX REPLACE "^lib" "" name "${name}")
  string(APPEND umbra_pc_private " -l${name}")
endforeach()
foreach(lib ${CMAKE_DL_LIBS})
  string(APPEND umbra_pc_private " -l${lib}")
endforeach()
string(APPEND umbra_pc_private " -pthread -lm")
file(RELATIVE_PATH umbra_pc_to_prefix "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/$" "" umbra_pc_to_prefix "${umbra_pc_to_prefix}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/umbra.pc
"prefix=\${pcfiledir}/${umbra_pc_to_prefix}
libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}

Name: umbra
Description: Volume renderer with volumetric shadows
Version: ${PROJECT_VERSION}
Libs: -L\${libdir} -lumbra
Libs.private:${umbra_pc_private}
Cflags: -I\${includedir}
")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/umbra.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

set(umbra_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/umbra)
install(EXPORT umbraTargets NAMESPACE umbra:: FILE umbraTargets.cmake DESTINATION ${umbra_cmake_dir})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/umbraConfig.cmake
"# find_package(umbra): the imported target umbra::umbra (libumbra.so and umbra.h).
include(\"\${CMAKE_CURRENT_LIST_DIR}/umbraTargets.cmake\")
")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/umbraConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/umbraConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/umbraConfigVersion.cmake
        DESTINATION ${umbra_cmake_dir})
