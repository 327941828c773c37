# TAPELINE_SANITIZE=ON instruments every target with ASan + UBSan (CI runs the test suite this way too).
if(TAPELINE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
