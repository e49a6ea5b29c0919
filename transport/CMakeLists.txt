# transport: the byte stream under a connection, plain TCP or TLS 1.3
# (OpenSSL, driven by Asio's socket readiness), shared by the server, the SDK, vlp-admin,
# vlp-loadgen and the system tests' clients (transport.h).
set(vlp_transport_sources kind.cpp transport.cpp tcp_transport.cpp tls_context.cpp tls_transport.cpp make_transport.cpp)
add_library(vlp_transport ${vlp_transport_sources})
vlp_target_defaults(vlp_transport)
# See server/CMakeLists.txt: GCC 12 false positives inside inlined Asio code.
set_property(SOURCE ${vlp_transport_sources} APPEND PROPERTY COMPILE_OPTIONS -Wno-null-dereference)
target_link_libraries(vlp_transport PUBLIC vlp_core Boost::headers OpenSSL::SSL Threads::Threads)
