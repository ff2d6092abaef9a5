# `cdem stability`: one case of each suite with one method writes its CSV row with the
# suite's verdict, and bad options are refused with what would be valid, before anything
# runs. The verdicts themselves are the scenario tests' (StaticsSuite.*).
# Run by ctest: cmake -DCDEM=... -DSCENES=... -DOUT=... -P stability_test.cmake
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

# A cube at rest on a plane (the comfortable suite) and a cube standing on a face tilted half
# a degree below the friction angle (the near-limit suite), with the default method.
execute_process(COMMAND ${CDEM} stability --scenes ${SCENES} --out ${OUT}/csv --methods crowned
                        --cases cube_on_plane,tilted_face_below --collision-times 5e-4
                RESULT_VARIABLE rc OUTPUT_VARIABLE table ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem stability failed (${rc}):\n${table}\n${err}")
endif()
foreach(pair "stability.csv;cube_on_plane,scene,crowned,0.0005,stand" "limits.csv;tilted_face_below,tilted_face,crowned,0.0005,stand")
  list(GET pair 0 csv)
  list(GET pair 1 row)
  file(STRINGS ${OUT}/csv/${csv} lines)
  list(LENGTH lines n)
  if(NOT n EQUAL 2)
    message(FATAL_ERROR "${csv}: a header and one row expected, ${n} lines:\n${lines}")
  endif()
  list(GET lines 0 header)
  if(NOT header MATCHES "^case,family,method,collision_time,outcome,.*,passed,drift,")
    message(FATAL_ERROR "${csv}: unexpected header ${header}")
  endif()
  list(GET lines 1 line)
  # Every column through `passed`: the case stands, as statics says.
  if(NOT line MATCHES "^${row},[^,]*,[^,]*,[^,]*,1,")
    message(FATAL_ERROR "${csv}: expected a passing row '${row},...', got\n${line}")
  endif()
endforeach()

# Refused before anything runs, exit 2, with what would be valid.
foreach(case "--scenes;${OUT}/none;no scene file ${OUT}/none/cube_on_plane.toml"
             "--cases;nothing;no case of suite 'all' is or begins with 'nothing' (valid: tower_cubes, "
             "--methods;witness;unknown method 'witness' (valid: crowned, face_centroid")
  list(GET case 0 option)
  list(GET case 1 value)
  list(GET case 2 expected)
  set(scenes --scenes ${SCENES})
  if(option STREQUAL "--scenes")
    set(scenes "")
  endif()
  execute_process(COMMAND ${CDEM} stability ${scenes} --out ${OUT}/refused --cases cube_on_plane
                          ${option} ${value}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE table ERROR_VARIABLE err)
  string(FIND "${err}" "${expected}" at)
  if(NOT rc EQUAL 2 OR at LESS 0)
    message(FATAL_ERROR "${option} ${value}: expected exit 2 and '${expected}', got ${rc}:\n${err}")
  endif()
  if(EXISTS ${OUT}/refused)
    message(FATAL_ERROR "${option} ${value}: a refused command wrote ${OUT}/refused")
  endif()
endforeach()
