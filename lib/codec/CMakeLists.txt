# The segment codec. Its decoder half needs only Draco (no CGAL, no Eigen).
ultron_module(codec
  SOURCES segment_grid.cpp draco_key_frame.cpp traversal.cpp position_predictor.cpp predictor_fit.cpp
          position_coder.cpp surface_rounding.cpp point_matching.cpp attribute_coder.cpp segment_format.cpp segment_encoder.cpp segment_decoder.cpp
  DEPS ultron_mesh draco::draco Threads::Threads)
# The predictor's floating-point feature must round identically everywhere:
# no fused multiply-add contraction (format-spec/codec.md, "Arithmetic").
target_compile_options(ultron_codec PRIVATE -ffp-contract=off)
