# strata render on the bundled mesh: a PNG of the right size, the same bytes twice; bad
# options and a file that is not a stream give a non-zero exit and a message.
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${STRATA} encode ${IN} -o ${WORK}/r.strata RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "encode failed: ${err}")
endif()
foreach(n 1 2)
  execute_process(COMMAND ${STRATA} render ${WORK}/r.strata -o ${WORK}/r${n}.png --levels 0,last --size 500x300 --edges
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "2 level\\(s\\) \\(0: [0-9]+ triangles, [0-9]+ bytes; [0-9]+: 9216 triangles, [0-9]+ bytes\\) -> .*r${n}.png \\(500x300\\)")
    message(FATAL_ERROR "render failed (${rc}):\n${out}\n${err}")
  endif()
endforeach()
file(SHA256 ${WORK}/r1.png h1)
file(SHA256 ${WORK}/r2.png h2)
if(NOT h1 STREQUAL h2)
  message(FATAL_ERROR "two renders of the same stream differ")
endif()
# The PNG signature and the IHDR chunk's width and height (500 = 0x1f4, 300 = 0x12c).
file(READ ${WORK}/r1.png head LIMIT 24 HEX)
if(NOT head STREQUAL "89504e470d0a1a0a0000000d49484452000001f40000012c")
  message(FATAL_ERROR "not a 500x300 PNG: ${head}")
endif()
# --morph: each level once per geomorph parameter.
execute_process(COMMAND ${STRATA} render ${WORK}/r.strata -o ${WORK}/m.png --levels 3,last --morph 0,0.5,1 --size 600x200
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "6 level\\(s\\) \\(3: [0-9]+ triangles.* -> .*m.png \\(600x200\\)")
  message(FATAL_ERROR "render --morph failed (${rc}):\n${out}\n${err}")
endif()
foreach(bad "--levels;0,99" "--levels;1,1" "--size;12x4000" "--size;9000x300" "--size;300" "--view;10" "--view;0,95"
            "--morph;2" "--morph;0,,1")
  execute_process(COMMAND ${STRATA} render ${WORK}/r.strata -o ${WORK}/bad.png ${bad}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0 OR NOT err MATCHES "strata: error: ")
    message(FATAL_ERROR "render ${bad} should fail with a message (${rc}): ${err}")
  endif()
endforeach()
execute_process(COMMAND ${STRATA} render ${IN} -o ${WORK}/bad.png RESULT_VARIABLE rc ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "STRATA_E_MAGIC")
  message(FATAL_ERROR "render of a mesh file should fail with STRATA_E_MAGIC (${rc}): ${err}")
endif()
