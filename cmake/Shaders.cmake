# Compiles each shaders/NAME.STAGE.glsl to SPIR-V with glslangValidator and embeds the
# words in a generated C++ source, so the binary needs no files beside it.
# Generated: build/shaders/NAME.STAGE.spv and build/shaders/embedded_shaders.cpp.
# A source whose NAME.STAGE is a key of `variants` ("NAME.STAGE=MACRO=v1,v2,...") is compiled once
# per value instead, with -DMACRO=v, to NAME.STAGE.v.spv (embedded as "NAME.STAGE.v").
function(vkdemo_compile_shaders target sources variants)
  set(out_dir ${CMAKE_BINARY_DIR}/shaders)
  file(MAKE_DIRECTORY ${out_dir})
  file(GLOB shader_includes CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.h ${CMAKE_SOURCE_DIR}/shaders/include/*.glsl)
  set(spv_files)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME)           # parallax.frag.glsl
    string(REGEX REPLACE "\\.glsl$" "" base ${name})   # parallax.frag
    string(REGEX MATCH "[^.]+$" stage ${base})         # frag
    set(outputs "${base}")
    set(defines "")
    foreach(v ${variants})
      if(v MATCHES "^${base}=([A-Z_0-9]+)=(.+)$")
        set(macro ${CMAKE_MATCH_1})
        string(REPLACE "," ";" values "${CMAKE_MATCH_2}")
        set(outputs "")
        foreach(value ${values})
          list(APPEND outputs "${base}.${value}")
          list(APPEND defines "-D${macro}=${value}")
        endforeach()
      endif()
    endforeach()
    foreach(out ${outputs})
      set(define "")
      if(defines)
        list(POP_FRONT defines define)
      endif()
      set(spv ${out_dir}/${out}.spv)
      add_custom_command(
        OUTPUT ${spv}
        COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.3 -S ${stage}
                -I${CMAKE_SOURCE_DIR}/shaders -DVKDEMO_GLSL=1 ${define} -o ${spv} ${src}
        DEPENDS ${src} ${shader_includes}
        COMMENT "glslangValidator ${name} ${define}"
        VERBATIM)
      list(APPEND spv_files ${spv})
    endforeach()
  endforeach()
  set(embedded ${out_dir}/embedded_shaders.cpp)
  add_custom_command(
    OUTPUT ${embedded}
    COMMAND ${CMAKE_COMMAND} -DOUT=${embedded} "-DSPV=${spv_files}" -P ${CMAKE_SOURCE_DIR}/cmake/EmbedSpirv.cmake
    DEPENDS ${spv_files} ${CMAKE_SOURCE_DIR}/cmake/EmbedSpirv.cmake
    COMMENT "Embedding SPIR-V"
    VERBATIM)
  add_library(${target} STATIC ${embedded})
  target_include_directories(${target} PUBLIC ${CMAKE_SOURCE_DIR}/src)
  set_property(GLOBAL PROPERTY VKDEMO_SPV_FILES "${spv_files}")
endfunction()
