gmnf_module(NAME noise
  SOURCES src/random.cpp src/noise.cpp
  DEPENDS gmnf::core gmnf::neighbors)
