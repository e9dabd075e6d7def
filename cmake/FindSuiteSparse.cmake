# FindSuiteSparse: the parts of SuiteSparse cmfm uses, CHOLMOD and KLU with their orderings; never
# UMFPACK (GPL), which no code calls. Debian's libsuitesparse-dev ships no CMake config before
# SuiteSparse 7. Defines the imported target SuiteSparse::SuiteSparse.
find_path(SuiteSparse_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
set(_cmfm_ss_libs cholmod klu btf amd camd colamd ccolamd suitesparseconfig)
set(SuiteSparse_LIBRARIES "")
foreach(_lib IN LISTS _cmfm_ss_libs)
  find_library(SuiteSparse_${_lib}_LIBRARY ${_lib})
  if(SuiteSparse_${_lib}_LIBRARY)
    list(APPEND SuiteSparse_LIBRARIES ${SuiteSparse_${_lib}_LIBRARY})
  endif()
endforeach()
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(SuiteSparse REQUIRED_VARS SuiteSparse_INCLUDE_DIR
  SuiteSparse_cholmod_LIBRARY SuiteSparse_klu_LIBRARY
  SuiteSparse_suitesparseconfig_LIBRARY)
if(SuiteSparse_FOUND AND NOT TARGET SuiteSparse::SuiteSparse)
  add_library(SuiteSparse::SuiteSparse INTERFACE IMPORTED)
  set_target_properties(SuiteSparse::SuiteSparse PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${SuiteSparse_LIBRARIES}")
endif()
mark_as_advanced(SuiteSparse_INCLUDE_DIR)
