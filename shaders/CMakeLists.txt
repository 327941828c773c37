# Compiles every shader to SPIR-V at build time and embeds it as a header (tapeline::shaders).
# A shader error fails the build with glslangValidator's message.
set(TAPELINE_SHADERS mesh.vert mesh.frag curve.vert curve.frag)
set(generated_dir ${CMAKE_CURRENT_BINARY_DIR}/include/tapeline/shaders)
set(headers)
foreach(src IN LISTS TAPELINE_SHADERS)
  string(REPLACE "." "_" var ${src})
  set(out ${generated_dir}/${var}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${generated_dir}
    COMMAND Vulkan::glslangValidator --quiet --target-env vulkan1.0 --vn spv_${var} -o ${out}
            ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    COMMENT "glslangValidator ${src}"
    VERBATIM)
  list(APPEND headers ${out})
endforeach()
add_custom_target(tapeline_shader_headers DEPENDS ${headers})
add_library(tapeline_shaders INTERFACE)
add_library(tapeline::shaders ALIAS tapeline_shaders)
target_include_directories(tapeline_shaders INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/include)
add_dependencies(tapeline_shaders tapeline_shader_headers)
