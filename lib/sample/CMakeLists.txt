ultron_module(sample
  SOURCES sample.cpp creature.cpp constant_sample.cpp varying_sample.cpp marching_tetrahedra.cpp
  DEPS ultron_mesh)
