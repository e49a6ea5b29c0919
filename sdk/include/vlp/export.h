#pragma once
// Marks the SDK's public API. libvlp_sdk.so is built with hidden visibility,
// so only what carries this macro is exported: firmware cannot come to
// depend on internals, and the internal modules (core, codec, proto,
// recording) cannot clash with the application's own copies of them.

#if defined(_WIN32)
#if defined(VLP_SDK_BUILDING)
#define VLP_SDK_EXPORT __declspec(dllexport)
#else
#define VLP_SDK_EXPORT __declspec(dllimport)
#endif
#else
#define VLP_SDK_EXPORT __attribute__((visibility("default")))
#endif
