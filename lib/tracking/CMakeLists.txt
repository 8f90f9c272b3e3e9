# Tracking and registration: with metrics, the only CGAL (AABB trees there, a kd-tree here) and Eigen.
ultron_module(tracking
  SOURCES block_cholesky.cpp deformation_graph.cpp fan_search.cpp registration.cpp surface_transfer.cpp surface_walk.cpp surface_fit.cpp
          mesh_tracker.cpp
  DEPS ultron_metrics ultron_encoder CGAL::CGAL Eigen3::Eigen Threads::Threads)
