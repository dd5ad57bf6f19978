# FindIceT.cmake -- IceT, the sort-last image compositor ParaView uses.
# Debian ships it inside ParaView: the headers IceT.h and IceTMPI.h in
# paraview-dev's paraview-5.11/vtkicet/ include folder, the libraries
# libvtkIceTCore-pv5.11.so and libvtkIceTMPI-pv5.11.so in paraview. A
# stand-alone IceT (libIceTCore, libIceTMPI) is found too.
#
# Sets IceT_FOUND, IceT_INCLUDE_DIR, IceT_CORE_LIBRARY, IceT_MPI_LIBRARY and
# the imported target IceT::IceT (both libraries). Hint: IceT_ROOT.
file(GLOB _icet_paraview_includes /usr/include/paraview-*/vtkicet/src/include /usr/local/include/paraview-*/vtkicet/src/include)
find_path(IceT_INCLUDE_DIR NAMES IceT.h IceTMPI.h
          HINTS ${IceT_ROOT}/include
          PATHS ${_icet_paraview_includes}
          PATH_SUFFIXES IceT icet)
find_library(IceT_CORE_LIBRARY NAMES IceTCore vtkIceTCore-pv5.11 vtkIceTCore-pv5.12 vtkIceTCore-pv5.10 vtkIceTCore
             HINTS ${IceT_ROOT}/lib)
find_library(IceT_MPI_LIBRARY NAMES IceTMPI vtkIceTMPI-pv5.11 vtkIceTMPI-pv5.12 vtkIceTMPI-pv5.10 vtkIceTMPI
             HINTS ${IceT_ROOT}/lib)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(IceT REQUIRED_VARS IceT_INCLUDE_DIR IceT_CORE_LIBRARY IceT_MPI_LIBRARY)
if(IceT_FOUND AND NOT TARGET IceT::IceT)
  add_library(IceT::IceT INTERFACE IMPORTED)
  set_target_properties(IceT::IceT PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${IceT_INCLUDE_DIR}"
                        INTERFACE_LINK_LIBRARIES "${IceT_MPI_LIBRARY};${IceT_CORE_LIBRARY}")
endif()
mark_as_advanced(IceT_INCLUDE_DIR IceT_CORE_LIBRARY IceT_MPI_LIBRARY)
