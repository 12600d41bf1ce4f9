# riskplan::ompl: OMPL as an imported target, used by the build tree and by the installed
# riskplanConfig.cmake alike (after find_package(ompl)).
#
# Debian's omplConfig.cmake (OMPL 1.5) defines no target, only OMPL_INCLUDE_DIRS and
# OMPL_LIBRARIES, resolved on the machine where find_package(ompl) runs. Linking riskplan to
# this target rather than to those variables keeps the consumer's paths out of the exported
# riskplanTargets.cmake: it names riskplan::ompl, which each consumer recreates from its own
# OMPL. Include directories of an imported target are SYSTEM for its consumers.
if(NOT TARGET riskplan::ompl)
  if(NOT OMPL_INCLUDE_DIRS OR NOT OMPL_LIBRARIES)
    message(FATAL_ERROR "riskplan::ompl: find_package(ompl) set no OMPL_INCLUDE_DIRS/OMPL_LIBRARIES")
  endif()
  add_library(riskplan::ompl INTERFACE IMPORTED)
  set_target_properties(riskplan::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
endif()
