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
target_link_libraries(mobimo_bci PRIVATE ${EDFLIB_LIBRARY} ${BIOSIG_LIBRARY} ${TORCH_LIBRARIES}
  Threads::Threads)
