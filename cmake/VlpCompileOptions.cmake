# Warnings and sanitizers shared by every vlp target: call vlp_target_defaults(t).
add_library(vlp_compile_options INTERFACE)
target_compile_options(vlp_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
  -Wformat=2 -Wimplicit-fallthrough)
if(VLP_WERROR)
  target_compile_options(vlp_compile_options INTERFACE -Werror)
endif()
if(VLP_SANITIZE)
  target_compile_options(vlp_compile_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(vlp_compile_options INTERFACE -fsanitize=address,undefined)
endif()

function(vlp_target_defaults target)
  target_link_libraries(${target} PRIVATE vlp_compile_options)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
endfunction()
