# TCP ingest and output on loopback.
ultron_test(net_test SOURCES tcp_url_test.cpp tcp_source_test.cpp tcp_sink_test.cpp loopback.cpp DEPS ultron_net)
