stem_add_module(core DEPS Eigen3::Eigen PRIVATE_DEPS yaml-cpp)
# Data files at run time (stem/core/paths.h): the source tree for binaries of this build tree, the
# install prefix's share/stem for programs linked against an installed stem.
target_compile_definitions(stem_core PRIVATE
  STEM_BINARY_DIR="${PROJECT_BINARY_DIR}"
  STEM_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/stem")
