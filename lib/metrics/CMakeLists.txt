ultron_module(metrics
  SOURCES surface_query.cpp surface_sampling.cpp frame_error.cpp color_error.cpp
  DEPS ultron_mesh CGAL::CGAL)
