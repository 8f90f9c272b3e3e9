# The decoder side (StreamingDecoder, SegmentReader) on damaged streams.
ultron_test(decoder_test SOURCES robustness_test.cpp ../mesh/test_meshes.cpp DEPS ultron_decoder ultron_sample)
