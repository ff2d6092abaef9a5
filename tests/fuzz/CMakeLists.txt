# libFuzzer targets (clang only), built by `make fuzz` in build/fuzz with CDEM_FUZZ=ON; the
# whole library is then compiled with the fuzzer's coverage instrumentation and ASan/UBSan.
foreach(name scene_fuzzer mesh_fuzzer)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cdem_io cdem cdem_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
