# Tracking and registration: the only CGAL (through metrics) and Eigen on the encoder side.
ultron_module(tracking
  SOURCES deformation_graph.cpp registration.cpp surface_transfer.cpp surface_fit.cpp mesh_tracker.cpp
  DEPS ultron_metrics ultron_encoder Eigen3::Eigen Threads::Threads)
