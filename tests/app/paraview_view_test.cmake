# ParaView draws compact frames as the particles' true shapes: the scene is run with compact
# and with full surfaces, then pvbatch runs paraview_check.py on the two (the view.py the run
# wrote, its image against the full frame's, the glyphs' volume).
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -DCHECK=... -DPARAVIEW_PYTHON=...
#   -P paraview_view_test.cmake
# Prints "SKIPPED: ..." (ctest's SKIP_REGULAR_EXPRESSION) when pvbatch cannot run here.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

find_program(PVBATCH pvbatch)
if(NOT PVBATCH)
  message("SKIPPED: no pvbatch (Debian's paraview; `make deps` installs it)")
  return()
endif()
# Debian's python3-paraview, the modules pvbatch runs, conflicts with python3-vtk9, which
# libvtk9-dev needs: `make deps` unpacks it into PARAVIEW_PYTHON instead of installing it.
if(EXISTS ${PARAVIEW_PYTHON})
  set(ENV{PYTHONPATH} "${PARAVIEW_PYTHON}")
endif()
file(WRITE ${OUT}/probe.py "import paraview.simple\n")
execute_process(COMMAND ${PVBATCH} ${OUT}/probe.py RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message("SKIPPED: pvbatch has no ParaView Python modules (`make deps` unpacks python3-paraview "
          "into ${PARAVIEW_PYTHON}):\n${err}")
  return()
endif()
# Debian's ParaView draws through GLX only (no EGL or OSMesa): without a display it needs
# an X server of its own, which xvfb-run gives it.
set(runner)
if("$ENV{DISPLAY}" STREQUAL "")
  find_program(XVFB_RUN xvfb-run)
  if(NOT XVFB_RUN)
    message("SKIPPED: no X display and no xvfb-run (Debian's xvfb) for pvbatch to draw in")
    return()
  endif()
  set(runner ${XVFB_RUN} -a -s "-screen 0 1024x768x24")
endif()

execute_process(COMMAND ${CDEM} run ${SCENE} --quiet --threads 1 --out ${OUT}/compact
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem run (compact) failed (${rc}):\n${err}")
endif()
file(READ ${SCENE} text)
string(REPLACE "surfaces = \"compact\"" "surfaces = \"full\"" full "${text}")
if(full STREQUAL text)
  message(FATAL_ERROR "${SCENE} has no line surfaces = \"compact\" to turn into \"full\"")
endif()
file(WRITE ${OUT}/full.toml "${full}")
execute_process(COMMAND ${CDEM} run ${OUT}/full.toml --quiet --threads 1 --out ${OUT}/full
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem run (full) failed (${rc}):\n${err}")
endif()

# xvfb-run started right after another Xvfb on the same display number can lose its socket
# to the old server's exit (pvbatch then reports "bad X server connection"): try again.
foreach(attempt 1 2 3)
  execute_process(COMMAND ${runner} ${PVBATCH} ${CHECK} ${OUT}/compact ${OUT}/full ${OUT}/image
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT "${out}${err}" MATCHES "bad X server connection")
    break()
  endif()
  message(STATUS "attempt ${attempt}: pvbatch found no X server; again")
endforeach()
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "paraview_check.py failed (${rc}):\n${err}")
endif()

# `cdem view RUN --png FILE`, as the README gives it: it finds ParaView's Python modules and
# a virtual display itself, with neither PYTHONPATH nor DISPLAY set.
unset(ENV{PYTHONPATH})
unset(ENV{DISPLAY})
execute_process(COMMAND ${CDEM} view ${OUT}/compact --png ${OUT}/view.png RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/view.png)
  message(FATAL_ERROR "cdem view --png exited ${rc} or wrote no ${OUT}/view.png:\n${err}")
endif()
file(READ ${OUT}/view.png signature LIMIT 8 HEX)
file(SIZE ${OUT}/view.png size)
if(NOT signature STREQUAL "89504e470d0a1a0a" OR size LESS 10000)
  message(FATAL_ERROR "${OUT}/view.png is not a drawn PNG (signature ${signature}, ${size} bytes)")
endif()
execute_process(COMMAND ${CDEM} view ${OUT} --png ${OUT}/none.png RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "^error: ${OUT}: no view.py here: give the output folder of a run")
  message(FATAL_ERROR "cdem view on a folder without view.py: expected exit 2 naming it, got ${rc}:\n${err}")
endif()
