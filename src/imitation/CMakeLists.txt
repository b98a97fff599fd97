# mobimo::imitation: motion-capture inputs (MVNX, BVH, MXTP over UDP); the imitation pipeline
# (posture mapping, IK, stabilization) lives in the same module.
# The BVH mappings shipped in config/mocap/ are compiled in, so a CMU file needs no flags and
# no installed data files.
file(GLOB MOBIMO_MOCAP_MAPPINGS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/config/mocap/*.yaml)
list(SORT MOBIMO_MOCAP_MAPPINGS)
# their text is embedded at configure time: an edited mapping reconfigures
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${MOBIMO_MOCAP_MAPPINGS})
set(MOBIMO_MOCAP_MAPPING_ENTRIES "")
foreach(mapping_file IN LISTS MOBIMO_MOCAP_MAPPINGS)
  file(READ ${mapping_file} mapping_text)
  get_filename_component(mapping_name ${mapping_file} NAME)
  string(APPEND MOBIMO_MOCAP_MAPPING_ENTRIES
    "    {\"config/mocap/${mapping_name}\", R\"mobimo_mapping(${mapping_text})mobimo_mapping\"},\n")
endforeach()
list(LENGTH MOBIMO_MOCAP_MAPPINGS MOBIMO_MOCAP_MAPPING_COUNT)
set(MOBIMO_MOCAP_MAPPINGS_CPP ${CMAKE_CURRENT_BINARY_DIR}/bvh_builtin_mappings.cpp)
file(CONFIGURE OUTPUT ${MOBIMO_MOCAP_MAPPINGS_CPP} CONTENT
"// Generated from config/mocap/*.yaml by src/imitation/CMakeLists.txt; do not edit.
#include <cstddef>

namespace mobimo::imitation::detail {
struct EmbeddedMapping {
  const char* file;
  const char* text;
};
extern const EmbeddedMapping kEmbeddedMappings[];
extern const std::size_t kEmbeddedMappingCount;
const EmbeddedMapping kEmbeddedMappings[] = {
@MOBIMO_MOCAP_MAPPING_ENTRIES@    {nullptr, nullptr}};
const std::size_t kEmbeddedMappingCount = @MOBIMO_MOCAP_MAPPING_COUNT@;
}  // namespace mobimo::imitation::detail
" @ONLY)

mobimo_add_module(imitation EXTRA_SOURCES ${MOBIMO_MOCAP_MAPPINGS_CPP})
find_package(yaml-cpp REQUIRED)
target_link_libraries(mobimo_imitation PUBLIC mobimo::core nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE yaml-cpp)
# The physics replay (physics_replay.hpp) uses MuJoCo when it is installed (libmujoco-dev).
find_library(MUJOCO_LIBRARY mujoco)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
if(MUJOCO_LIBRARY AND MUJOCO_INCLUDE_DIR)
  target_include_directories(mobimo_imitation SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(mobimo_imitation PRIVATE ${MUJOCO_LIBRARY})
  target_compile_definitions(mobimo_imitation PRIVATE MOBIMO_HAS_MUJOCO=1)
else()
  message(STATUS "MuJoCo not found: mobimo replay reports that it is unavailable")
endif()
