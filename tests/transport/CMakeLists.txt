# transport/: TLS contexts from settings, every file checked and named.
vlp_add_test(transport_unit_test SOURCES tls_context_test.cpp kind_test.cpp LIBS vlp_transport)
