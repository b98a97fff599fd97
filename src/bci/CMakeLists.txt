# mobimo::bci: EEG files (EDFlib, BioSig), preprocessing, the synthetic EEG generator, FBCSP +
# shrinkage LDA, the ConvNets (libtorch, only in nets.cpp), the streaming decoder and the
# simulated user study on the goal menu (mobimo::assist).
mobimo_add_module(bci)
target_link_libraries(mobimo_bci PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json mobimo::assist)
find_library(EDFLIB_LIBRARY NAMES edf REQUIRED)
find_path(EDFLIB_INCLUDE_DIR edflib.h REQUIRED)
# BioSig's pkg-config flags define odd macros; the library and its C header are enough
find_library(BIOSIG_LIBRARY NAMES biosig REQUIRED)
# libtorch (Debian libtorch-dev): its headers stay out of mobimo's public headers
find_package(Torch REQUIRED)
target_include_directories(mobimo_bci SYSTEM PRIVATE ${EDFLIB_INCLUDE_DIR} ${TORCH_INCLUDE_DIRS})
# build tree: the found libraries; an installed mobimo links the plain names (mobimoConfig.cmake
# needs no find_dependency(Torch))
target_link_libraries(mobimo_bci
  PRIVATE $<BUILD_INTERFACE:${EDFLIB_LIBRARY}> $<BUILD_INTERFACE:${BIOSIG_LIBRARY}>
          $<BUILD_INTERFACE:Threads::Threads>
  INTERFACE $<INSTALL_INTERFACE:edf> $<INSTALL_INTERFACE:biosig> $<INSTALL_INTERFACE:torch>
            $<INSTALL_INTERFACE:torch_cpu> $<INSTALL_INTERFACE:c10> $<INSTALL_INTERFACE:pthread>)
foreach(lib IN LISTS TORCH_LIBRARIES)
  target_link_libraries(mobimo_bci PRIVATE $<BUILD_INTERFACE:${lib}>)
endforeach()
