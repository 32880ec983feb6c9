# Headless rendering: a software rasterizer over plain arrays, a bitmap font for
# labels and colour bars, PNG encoding (libpng). Depends on core and io only.
find_package(PNG QUIET)
gmnf_require(PNG_FOUND "libpng" libpng-dev)
gmnf_module(NAME render
  SOURCES src/image.cpp src/rasterizer.cpp src/text.cpp
  DEPENDS gmnf::core gmnf::io OpenMP::OpenMP_CXX
  PRIVATE_DEPENDS PNG::PNG)
