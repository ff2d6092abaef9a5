# `cdem sweep STUDY`: two frictions by two seeds of a dozen grains. Every case runs as its own
# process with the parameter really set in its scene; results.csv has a row a case and
# summary.csv a row a friction over both seeds; a second call runs nothing, and after one
# case's report is removed only that case; an interrupted case continues from its
# checkpoint; slurm.sh names each case's scene for its task and runs one; --collect lists what
# is missing; and bad studies are refused, exit 2, naming the file and the key, writing nothing.
# Run by ctest: cmake -DCDEM=... -DSTUDY=... -DCROWDED=... -DOUT=... -P sweep_test.cmake
file(REMOVE_RECURSE ${OUT})
set(S ${OUT}/study)

function(sweep expect_rc)
  execute_process(COMMAND ${CDEM} sweep ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "cdem sweep ${ARGN} exited with ${rc}, not ${expect_rc}:\n${out}${err}")
  endif()
  set(err "${err}" PARENT_SCOPE)
endfunction()

function(must_match text regex what)
  if(NOT "${text}" MATCHES "${regex}")
    message(FATAL_ERROR "${what}: expected to match '${regex}':\n${text}")
  endif()
endfunction()

# The report.json of every case, by modification time: what a second call must leave alone.
function(report_times var)
  set(times "")
  foreach(c ${cases})
    file(TIMESTAMP ${S}/runs/${c}/report.json t "%Y-%m-%d %H:%M:%S")
    file(SIZE ${S}/runs/${c}/report.json size)
    file(READ ${S}/runs/${c}/report.json text)
    string(MD5 sum "${text}")
    list(APPEND times "${t}/${size}/${sum}")
  endforeach()
  set(${var} "${times}" PARENT_SCOPE)
endfunction()

sweep(0 ${STUDY} --out ${S} --jobs 2 --no-charts)
must_match("${err}" "0 of 4 cases done, 4 to run, 2 at once" "the first call's plan")
# 0.03 s of a pour: the grains are still falling, and the sweep says so.
must_match("${err}" "warning: not at rest when analysed \\(4; results.csv: settled = 0\\)" "the unsettled cases")

# Four cases, each with its friction in the first interaction and its seed in the insertion.
set(cases "")
foreach(mu 0.2 0.6)
  foreach(seed 1 2)
    set(c tiny__friction=${mu}__seed=${seed})
    list(APPEND cases ${c})
    set(scene ${S}/runs/${c}/scene.toml)
    if(NOT EXISTS ${scene} OR NOT EXISTS ${S}/runs/${c}/report.json OR NOT EXISTS ${S}/runs/${c}/analysis/analysis.json)
      message(FATAL_ERROR "case ${c}: no scene, report or analysis in ${S}/runs/${c}")
    endif()
    file(READ ${scene} text)
    string(FIND "${text}" "[[interaction]]" first)
    string(SUBSTRING "${text}" ${first} 120 interaction)
    must_match("${interaction}" "\nfriction = ${mu}\n" "${c}: the first interaction's friction")
    string(FIND "${text}" "[[insertion]]" at)
    string(SUBSTRING "${text}" ${at} -1 insertion)
    must_match("${insertion}" "\nseed = ${seed}\n" "${c}: the insertion's seed")
    # The second interaction keeps the base's friction.
    string(FIND "${text}" "[[interaction]]" second REVERSE)
    string(SUBSTRING "${text}" ${second} 120 interaction)
    must_match("${interaction}" "\nfriction = 0.4\n" "${c}: the second interaction's friction")
    file(READ ${S}/runs/${c}/report.json report)
    string(JSON status GET "${report}" status)
    if(NOT status STREQUAL "end_time")
      message(FATAL_ERROR "${c}: status '${status}'")
    endif()
  endforeach()
endforeach()

# results.csv: a row a case, with its friction and seed; summary.csv: a row a friction, count 2.
file(STRINGS ${S}/results.csv rows)
list(LENGTH rows n)
if(NOT n EQUAL 5)
  message(FATAL_ERROR "results.csv has ${n} lines, not a header and 4 rows:\n${rows}")
endif()
list(GET rows 0 head)
must_match("${head}" "^case,friction,seed,status,time_s,.*,steps,.*run_wall_s,run_cpu_s,.*mean_coordination,.*wall_contacts_per_particle.*,settled,.*mechanical_coordination,.*fabric_anisotropy" "results.csv's header")
if(head MATCHES ",core\\.|,state\\.|,fabric\\.")
  message(FATAL_ERROR "results.csv repeats the summary's nested tables: ${head}")
endif()
set(k 1)
foreach(mu 0.2 0.6)
  foreach(seed 1 2)
    list(GET rows ${k} row)
    must_match("${row}" "^tiny__friction=${mu}__seed=${seed},${mu},${seed},end_time,0.030*[0-9]*," "results.csv row ${k}")
    math(EXPR k "${k} + 1")
  endforeach()
endforeach()
file(STRINGS ${S}/summary.csv summary)
list(LENGTH summary n)
list(GET summary 0 head)
must_match("${head}" "^friction,count,time_s_mean,time_s_std," "summary.csv's header")
if(NOT n EQUAL 3)
  message(FATAL_ERROR "summary.csv has ${n} lines, not a header and 2 rows:\n${summary}")
endif()
list(GET summary 1 row1)
list(GET summary 2 row2)
must_match("${row1}" "^0.2,2," "summary.csv's first row")
must_match("${row2}" "^0.6,2," "summary.csv's second row")
file(STRINGS ${S}/study.csv index)
list(GET index 1 first)
must_match("${first}" "^0,tiny__friction=0.2__seed=1,0.2,1,runs/tiny__friction=0.2__seed=1/scene.toml$" "study.csv")

# Again: nothing to run, nothing rewritten.
report_times(before)
sweep(0 ${STUDY} --out ${S} --jobs 2 --no-charts)
must_match("${err}" "4 of 4 cases done, 0 to run" "the second call's plan")
report_times(after)
if(NOT before STREQUAL after)
  message(FATAL_ERROR "a second call rewrote reports:\n${before}\n${after}")
endif()

# Without its report, a case runs again, and only it.
list(GET cases 1 redo)
file(REMOVE ${S}/runs/${redo}/report.json)
sweep(0 ${STUDY} --out ${S} --jobs 2 --no-charts)
must_match("${err}" "3 of 4 cases done, 1 to run" "the plan with one report gone")
must_match("${err}" "\\[1/1\\] ${redo}: end_time" "the rerun case")
report_times(again)
foreach(i 0 2 3)
  list(GET before ${i} b)
  list(GET again ${i} a)
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "case ${i} ran again, though only case 1 lost its report")
  endif()
endforeach()

# Interrupted half-way (its report says so, its checkpoint is at 0.01 s): it continues from
# the checkpoint to the scene's 0.03 s.
list(GET cases 2 cont)
execute_process(COMMAND ${CDEM} run ${S}/runs/${cont}/scene.toml --out ${S}/runs/${cont} --overwrite --end-time 0.01
                        --quiet --threads 1 RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem run to 0.01 s failed (${rc}):\n${err}")
endif()
file(READ ${S}/runs/${cont}/report.json report)
string(REPLACE "\"status\": \"end_time\"" "\"status\": \"interrupted (SIGTERM)\"" report "${report}")
file(WRITE ${S}/runs/${cont}/report.json "${report}")
sweep(0 ${STUDY} --out ${S} --jobs 2 --no-charts)
must_match("${err}" "3 of 4 cases done, 1 to run \\(1 continued from a checkpoint" "the plan with an interrupted case")
file(GLOB continued ${S}/runs/${cont}/series_from_step_*.pvd)
file(READ ${S}/runs/${cont}/report.json report)
string(JSON time GET "${report}" time_s)
if(NOT continued OR time LESS 0.0299)
  message(FATAL_ERROR "${cont} did not continue from its checkpoint to 0.03 s (t = ${time}, '${continued}')")
endif()

# slurm.sh: tasks 0 to 3, task i for case i of study.csv; one task run by hand.
sweep(0 ${STUDY} --out ${S} --slurm --slurm-time 2:00:00 --slurm-mem 1G --slurm-partition short)
file(READ ${S}/slurm.sh slurm)
must_match("${slurm}" "\n#SBATCH --array=0-3\n" "slurm.sh's array")
must_match("${slurm}" "\n#SBATCH --cpus-per-task=1\n#SBATCH --time=2:00:00\n#SBATCH --mem=1G\n#SBATCH --partition=short\n" "slurm.sh's resources")
must_match("${slurm}" "\nexport OMP_NUM_THREADS=" "slurm.sh's threads")
must_match("${slurm}" " run \"runs/\\$name/scene.toml\" --out \"runs/\\$name\" --overwrite --threads 1" "slurm.sh's run line")
must_match("${slurm}" " analyze \"runs/\\$name/packing.toml\" --out \"runs/\\$name/analysis\"" "slurm.sh's analyze line")
must_match("${slurm}" "\n#SBATCH --ntasks=1\n" "slurm.sh's one process a case")
# Each case's run shared by 4 processes: srun starts them, the analysis stays one process.
sweep(0 ${STUDY} --out ${OUT}/tasks --slurm --slurm-tasks 4)
file(READ ${OUT}/tasks/slurm.sh tasks)
must_match("${tasks}" "\n#SBATCH --ntasks=4\n" "slurm.sh's tasks")
must_match("${tasks}" "srun \"\\$CDEM\" run \"runs/\\$name/scene.toml\"" "slurm.sh's srun line")
must_match("${tasks}" "\n  \"\\$CDEM\" analyze " "slurm.sh's analysis without srun")
set(k 0)
foreach(c ${cases})
  must_match("${slurm}" "\n  ${k}\\) name=${c} ;;\n" "slurm.sh's task ${k}")
  math(EXPR row "${k} + 1")
  list(GET index ${row} line)
  must_match("${line}" "^${k},${c}," "study.csv's row of task ${k}")
  set(k ${row})
endforeach()
if(NOT EXISTS ${S}/parallel.txt)
  message(FATAL_ERROR "no parallel.txt")
endif()
list(GET cases 3 last)
file(REMOVE_RECURSE ${S}/runs/${last}/analysis)
file(REMOVE ${S}/runs/${last}/report.json)
execute_process(COMMAND bash ${S}/slurm.sh 3 RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${S}/runs/${last}/analysis/analysis.json OR NOT out MATCHES "${last}: end_time")
  message(FATAL_ERROR "slurm.sh 3 did not run ${last} (${rc}):\n${out}${err}")
endif()

# --collect gathers what finished and lists what did not.
file(REMOVE_RECURSE ${S}/runs/${last}/analysis)
sweep(3 ${STUDY} --out ${S} --collect --no-charts)
must_match("${err}" "3 of 4 cases analysed" "--collect's count")
must_match("${err}" "not finished \\(1\\):\n  ${last} \\(end_time, not analysed\\)" "--collect's list")
file(STRINGS ${S}/summary.csv summary)
list(GET summary 2 row2)
must_match("${row2}" "^0.6,1," "summary.csv without the missing case")

get_filename_component(base ${STUDY} DIRECTORY)

# A study that asks no analysis ([run] analyze = false): each case is run, never analysed, and
# is done once its run is; results.csv has the runs' own columns; slurm.sh analyses nothing.
set(R ${OUT}/run_only)
file(WRITE ${OUT}/run_only.toml "base = \"${base}/base.toml\"\nname = \"runonly\"\n"
           "[parameters]\n\"interaction[0].friction\" = [0.2, 0.6]\n[run]\nanalyze = false\n")
sweep(0 ${OUT}/run_only.toml --out ${R} --jobs 2 --no-charts)
must_match("${err}" "\\] runonly__friction=0.6: end_time, [0-9.]+ s, not analysed" "a run-only case's line")
must_match("${err}" "2 of 2 cases run; results:" "a run-only study's count")
file(GLOB analyses ${R}/runs/*/analysis)
if(analyses)
  message(FATAL_ERROR "a study with analyze = false analysed: ${analyses}")
endif()
file(STRINGS ${R}/results.csv rows)
list(LENGTH rows n)
list(GET rows 2 row)
if(NOT n EQUAL 3 OR NOT row MATCHES "^runonly__friction=0.6,0.6,end_time,0.030*[0-9]*,")
  message(FATAL_ERROR "the run-only study's results.csv:\n${rows}")
endif()
sweep(0 ${OUT}/run_only.toml --out ${R} --no-charts)
must_match("${err}" "2 of 2 cases done, 0 to run" "a run-only study run again")
sweep(0 ${OUT}/run_only.toml --out ${R} --slurm)
file(READ ${R}/slurm.sh slurm)
if(slurm MATCHES " analyze ")
  message(FATAL_ERROR "slurm.sh of a run-only study analyses:\n${slurm}")
endif()

# Bad studies: exit 2, the file and the key named, nothing written.
set(bad ${OUT}/bad)
file(MAKE_DIRECTORY ${bad})
function(refused name body regex)
  file(WRITE ${bad}/${name}.toml "base = \"${base}/base.toml\"\n${body}")
  execute_process(COMMAND ${CDEM} sweep ${bad}/${name}.toml --out ${bad}/${name}_out
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "^error: ${bad}/${name}.toml(:[0-9]+:[0-9]+)?: ${regex}")
    message(FATAL_ERROR "${name}: expected exit 2 and '${regex}', got ${rc}:\n${err}")
  endif()
  if(EXISTS ${bad}/${name}_out)
    message(FATAL_ERROR "${name}: a refused study wrote ${bad}/${name}_out")
  endif()
endfunction()
refused(unknown_key "[parameters]\n\"interaction[0].frction\" = [0.1]\n"
        "parameters: \"interaction\\[0\\].frction\": the base scene .*base.toml has no key 'frction' in interaction\\[0\\]; its keys there: .*friction.*; did you mean 'friction'\\?")
refused(empty_list "[parameters]\n\"interaction[0].friction\" = []\n"
        "parameters: \"interaction\\[0\\].friction\": the list of values is empty; give at least one")
refused(index "[parameters]\n\"interaction[2].friction\" = [0.1]\n"
        "parameters: \"interaction\\[2\\].friction\": interaction in the base scene .* has 2 entries: valid indices are 0 to 1")
refused(unequal "[parameters.mu]\n\"interaction[0].friction\" = [0.1, 0.2]\n\"interaction[1].friction\" = [0.1]\n"
        "parameters.mu: \"interaction\\[1\\].friction\" has 1 values and \"interaction\\[0\\].friction\" 2")
refused(range "[parameters]\n\"interaction[0].friction\" = { from = 0.1, to = 0.5 }\n"
        "parameters: \"interaction\\[0\\].friction\": give the range either steps")
refused(no_parameters "name = \"x\"\n" "the study varies nothing")
refused(misspelt "[parameters]\n\"interaction[0].friction\" = [0.1]\n[runs]\nthreads = 1\n" "runs: unknown key in the study; did you mean 'run'\\?")
# A value the scene reader refuses: the case and the reader's own message.
file(WRITE ${bad}/value.toml "base = \"${base}/base.toml\"\n[parameters]\n\"interaction[0].friction\" = [0.3, -1.0]\n")
execute_process(COMMAND ${CDEM} sweep ${bad}/value.toml --out ${bad}/value_out RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "^error: ${bad}/value.toml: case value__friction=-1.0: the scene reader refuses the scene it makes \\(its line [0-9]+: friction = -1.0\\): interaction\\[0\\].friction: " OR EXISTS ${bad}/value_out)
  message(FATAL_ERROR "a friction of -1: expected exit 2 naming the case and the key, nothing written; got ${rc}:\n${err}")
endif()
# A count that passes the region's fill estimate but does not fit: refused before anything
# runs, with the case, the study, and the scene's line of the count.
file(WRITE ${bad}/crowded.toml "base = \"${base}/base.toml\"\n[parameters]\n\"insertion[0].count\" = [12, ${CROWDED}]\n")
execute_process(COMMAND ${CDEM} sweep ${bad}/crowded.toml --out ${bad}/crowded_out RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "^error: ${bad}/crowded.toml: case crowded__count=${CROWDED}: the scene reader refuses the scene it makes \\(its line [0-9]+: count = ${CROWDED}\\): insertion\\[0\\].count: at t = 0 s: placed only [0-9]+ of ${CROWDED} particles" OR EXISTS ${bad}/crowded_out)
  message(FATAL_ERROR "a count that does not fit: expected exit 2 naming the case and the line, nothing written; got ${rc}:\n${err}")
endif()

# `cdem run` on such a scene: the same refusal, at the line of its count.
file(READ ${base}/base.toml text)
string(REPLACE "count = 12" "count = ${CROWDED}" text "${text}")
file(WRITE ${bad}/crowded_scene.toml "${text}")
execute_process(COMMAND ${CDEM} run ${bad}/crowded_scene.toml --out ${bad}/crowded_run RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "^error: ${bad}/crowded_scene.toml:[0-9]+:[0-9]+: insertion\\[0\\].count: at t = 0 s: placed only" OR EXISTS ${bad}/crowded_run)
  message(FATAL_ERROR "cdem run with a count that does not fit: expected exit 2 at the count's line, nothing written; got ${rc}:\n${err}")
endif()

# The study's default output folder (out/sweeps/NAME, relative to where it is started) and a
# relative --out, started from another folder; then continued from a third, by its absolute
# path, with nothing left to run.
file(MAKE_DIRECTORY ${OUT}/elsewhere ${OUT}/third)
execute_process(COMMAND ${CDEM} sweep ${STUDY} --jobs 2 --no-charts WORKING_DIRECTORY ${OUT}/elsewhere
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/elsewhere/out/sweeps/tiny/results.csv)
  message(FATAL_ERROR "the default output folder, started in ${OUT}/elsewhere: exit ${rc}, or no out/sweeps/tiny/results.csv:\n${err}")
endif()
execute_process(COMMAND ${CDEM} sweep ${STUDY} --out relative/tiny --jobs 2 --no-charts WORKING_DIRECTORY ${OUT}/elsewhere
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/elsewhere/relative/tiny/runs/tiny__friction=0.6__seed=2/analysis/analysis.json)
  message(FATAL_ERROR "a relative --out: exit ${rc}, or its last case not analysed:\n${err}")
endif()
file(RELATIVE_PATH study_from_third ${OUT}/third ${STUDY})
execute_process(COMMAND ${CDEM} sweep ${study_from_third} --out ${OUT}/elsewhere/out/sweeps/tiny --jobs 2 --no-charts
                WORKING_DIRECTORY ${OUT}/third RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT err MATCHES "4 of 4 cases done, 0 to run")
  message(FATAL_ERROR "the same study from another folder did not find its cases done (${rc}):\n${err}")
endif()
# A start that failed half-way (a case's folder made, nothing run) continues in that folder.
file(REMOVE_RECURSE ${OUT}/elsewhere/relative/tiny/runs/tiny__friction=0.2__seed=1/report.json
                    ${OUT}/elsewhere/relative/tiny/runs/tiny__friction=0.2__seed=1/analysis)
execute_process(COMMAND ${CDEM} sweep ${study_from_third} --out ../elsewhere/relative/tiny --jobs 2 --no-charts
                WORKING_DIRECTORY ${OUT}/third RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT err MATCHES "3 of 4 cases done, 1 to run")
  message(FATAL_ERROR "a half-made study, continued from another folder (${rc}):\n${err}")
endif()
message(STATUS "4 cases run, rerun only as needed, continued, emitted for Slurm and collected; bad studies refused")
