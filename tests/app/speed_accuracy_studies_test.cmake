# The studies of docs/speed_accuracy/studies are valid: cdem sweep --slurm reads each, builds
# every case's world as cdem run would, and writes the case scenes, without running them. A
# scene key renamed or a range the schema no longer takes fails here, not hours into the
# study. Run by ctest:
# cmake -DCDEM=... -DSTUDIES=docs/speed_accuracy/studies -DOUT=... -P speed_accuracy_studies_test.cmake
file(REMOVE_RECURSE ${OUT})
file(GLOB studies ${STUDIES}/*.toml)
list(LENGTH studies n)
if(n LESS 10)
  message(FATAL_ERROR "${STUDIES} holds ${n} studies; the speed-accuracy chart needs its 10 or more")
endif()
set(total 0)
foreach(study ${studies})
  get_filename_component(name ${study} NAME_WE)
  execute_process(COMMAND ${CDEM} sweep ${study} --out ${OUT}/${name} --slurm
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cdem sweep ${name} --slurm failed (${rc}):\n${err}")
  endif()
  file(GLOB cases ${OUT}/${name}/runs/*/scene.toml)
  list(LENGTH cases m)
  # A study of one setting measures nothing against its reference.
  if(m LESS 2)
    message(FATAL_ERROR "${name}: ${m} case(s); a sweep needs two settings or more")
  endif()
  math(EXPR total "${total} + ${m}")
endforeach()
message(STATUS "${n} studies, ${total} case scenes, each built as cdem run would")
