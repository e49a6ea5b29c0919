# transport/: TLS contexts from settings, every file checked and named; the
# TLS transport over loopback.
vlp_add_test(transport_unit_test SOURCES tls_context_test.cpp kind_test.cpp tls_transport_test.cpp LIBS vlp_transport)
# GCC 12 sees null dereferences inside Asio's io_context in coroutine code
# (false positives, as elsewhere in tests/).
set_property(SOURCE tls_transport_test.cpp APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
