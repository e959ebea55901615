# ASan + UBSan for the `asan` preset. Applied globally so that tests and libraries agree.
if(STEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer + ASan + UBSan for the `fuzz` preset (clang): everything is instrumented for coverage;
# only the fuzz_<name> executables link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(STEM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
