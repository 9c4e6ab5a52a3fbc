opticap_add_library(io
  SOURCES
    src/c3d_file.cc
  PUBLIC_DEPS opticap::core
)
