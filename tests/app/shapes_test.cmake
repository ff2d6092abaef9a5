# `cdem shapes SCENE` against closed forms, the run report's copy of the same table, and a
# missing scene. The scene (data/scenes/tests/shapes_report.toml) has sharp shapes, so that
# the exact forms apply.
# Run by ctest: cmake -DCDEM=... -DSCENE=... -DOUT=... -P shapes_test.cmake
#
# Tolerances. The mass properties of polytopes, spheres and rounded polytopes (Steiner) are
# exact integrals, and an unrounded ellipsoid's quadrature is exact to rounding
# (geometry/curved_mass.h); the JSON holds 12 digits, so 1e-9 relative. The mesh is read by
# assimp in single precision: its 2 mm coordinates are off by up to 2^-24 relative, so its
# volume and moments are held to 1e-6. CMake cannot do arithmetic on decimals, so each bound
# is written out: the closed form +- the tolerance.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

# Default output: shapes.json in the scene's output directory (relative to the working one).
execute_process(COMMAND ${CDEM} shapes ${SCENE} WORKING_DIRECTORY ${OUT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE table ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem shapes failed (${rc}):\n${err}")
endif()
set(shapes_json ${OUT}/out/shapes_report/shapes.json)
if(NOT EXISTS ${shapes_json})
  message(FATAL_ERROR "cdem shapes wrote no ${shapes_json}:\n${err}")
endif()
foreach(name cube rounded_cube ball egg ell)
  if(NOT table MATCHES "\n${name} ")
    message(FATAL_ERROR "the printed table has no row for '${name}':\n${table}")
  endif()
endforeach()
file(READ ${shapes_json} json)
string(JSON shapes GET "${json}" shapes)

function(shape_index name out)
  string(JSON n LENGTH "${shapes}")
  math(EXPR last "${n} - 1")
  foreach(i RANGE ${last})
    string(JSON s GET "${shapes}" ${i} name)
    if(s STREQUAL name)
      set(${out} ${i} PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "shapes.json has no shape '${name}'")
endfunction()

# expect(SHAPE LO HI KEY...): the shape's value at KEY... lies in [LO, HI].
function(expect shape lo hi)
  shape_index(${shape} i)
  string(JSON v GET "${shapes}" ${i} ${ARGN})
  if(NOT (v GREATER_EQUAL lo AND v LESS_EQUAL hi))
    message(FATAL_ERROR "${shape} ${ARGN} = ${v}, expected within [${lo}, ${hi}]")
  endif()
endfunction()

# Cube, a = 4 mm: V = a^3, I/m = a^2 / 6 about every axis, bounding radius a sqrt(3) / 2,
# and the least surface mass ratio 1/4 (a corner pushed along a face normal: 1 / (1 + 3)).
expect(cube 6.3999999936e-08 6.4000000064e-08 volume_m3)
foreach(k 0 1 2)
  expect(cube 2.666666664e-06 2.66666666933e-06 principal_moments_per_mass_m2 ${k})
endforeach()
expect(cube 0.00346410161167 0.0034641016186 bounding_radius_m)
expect(cube 0.24999999975 0.25000000025 surface_mass_ratio)
expect(cube 8 8 vertices)
expect(cube 6 6 faces)
# Of glass (2500 kg/m^3) and steel (7800): m = rho a^3, I = m a^2 / 6.
expect(cube 0.00015999999984 0.00016000000016 materials 0 mass_kg)
expect(cube 1.33119999867e-09 1.33120000133e-09 materials 1 principal_moments_kg_m2 0)
# Rounded: a 3.6 mm core grown by r = 0.2 mm, V = c^3 + 6 c^2 r + 3 pi c r^2 + 4/3 pi r^3.
expect(rounded_cube 6.35986782844e-08 6.35986784116e-08 volume_m3)
expect(rounded_cube 0.0002 0.0002 rounding_m)
# Sphere, R = 2 mm: V = 4/3 pi R^3, I/m = 2/5 R^2, and a mass ratio of 1.
expect(ball 3.35103216048e-08 3.35103216718e-08 volume_m3)
foreach(k 0 1 2)
  expect(ball 1.5999999984e-06 1.6000000016e-06 principal_moments_per_mass_m2 ${k})
endforeach()
expect(ball 0.99999999 1.00000001 surface_mass_ratio)
# Ellipsoid, semi-axes (3, 2, 1.5) mm: V = 4/3 pi a b c, I_x / m = (b^2 + c^2) / 5 and so on.
expect(egg 3.76991118054e-08 3.76991118808e-08 volume_m3)
expect(egg 1.24999999875e-06 1.25000000125e-06 principal_moments_per_mass_m2 0)
expect(egg 2.24999999775e-06 2.25000000225e-06 principal_moments_per_mass_m2 1)
expect(egg 2.5999999974e-06 2.6000000026e-06 principal_moments_per_mass_m2 2)
# Aspect ratios from the extents along the principal axes: the egg's are 6, 4 and 3 mm,
# so elongation I / L = 4/6 and flatness S / I = 3/4; a cube's and a sphere's are 1.
expect(egg 0.666666666 0.666666667 elongation)
expect(egg 0.749999999 0.750000001 flatness)
expect(egg 0.005999999 0.006000001 extents_m 0)
expect(cube 0.999999999 1.000000001 elongation)
expect(ball 0.999999999 1.000000001 flatness)
# The L-shaped mesh of three 2 mm squares, 2 mm thick (shapes/ell.obj): 24 mm^3; its hull
# is a prism of 2 mm over the pentagon (0,0) (4,0) (4,2) (2,4) (0,4) mm, of area 14 mm^2,
# so 28 mm^3 and 7/6 of the mesh. The pentagon is the 4 mm square less the triangle at its
# corner (4,4): its centroid (32 - 2 * 10/3) / 14 = 38/21 mm along x and y; the prism's at
# half its thickness. Second moments of the pentagon about its centroid (mm^4): S_xx =
# S_yy = 16.8254, S_xy = -3.8413, so per unit mass (mm^2): about z (S_xx + S_yy) / A =
# 2.40363; about the in-plane diagonals ((S_xx + S_yy) / 2 -+ S_xy) / A + h^2 / 12 =
# 1.26077 and 1.80952, in ascending order.
expect(ell 2.7999972e-08 2.8000028e-08 volume_m3)
expect(ell 2.3999976e-08 2.4000024e-08 mesh mesh_volume_m3)
expect(ell 1.1666655 1.16666783333 mesh hull_ratio)
expect(ell 0 0 mesh degenerate_triangles)
expect(ell 1 1 mesh parts)
expect(ell 0.001809522 0.00180952561905 centroid_m 0)
expect(ell 0.001809522 0.00180952561905 centroid_m 1)
expect(ell 0.000999999 0.001000001 centroid_m 2)
expect(ell 1.26076971429e-06 1.26077223583e-06 principal_moments_per_mass_m2 0)
expect(ell 1.809522e-06 1.80952561905e-06 principal_moments_per_mass_m2 1)
expect(ell 2.40362571429e-06 2.40363052154e-06 principal_moments_per_mass_m2 2)
# The largest moment's axis is the prism's: +-z in the mesh's frame.
shape_index(ell i)
string(JSON z GET "${shapes}" ${i} principal_axes 2 2)
if(NOT (z GREATER 0.999999999 OR z LESS -0.999999999))
  message(FATAL_ERROR "ell: the axis of the largest moment has z = ${z}, expected +-1")
endif()
shape_index(ell i)
string(JSON units GET "${shapes}" ${i} mesh units)
if(NOT units MATCHES "unchecked")
  message(FATAL_ERROR "ell: units '${units}': without expected_size they are unchecked")
endif()

# The run's report carries the same table, value for value.
execute_process(COMMAND ${CDEM} run ${SCENE} --quiet --threads 1 --out ${OUT}/run
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cdem run failed (${rc}):\n${err}")
endif()
file(READ ${OUT}/run/report.json report)
string(JSON reported GET "${report}" shapes)
if(NOT reported STREQUAL shapes)
  message(FATAL_ERROR "report.json's shapes differ from shapes.json's:\n${reported}\n---\n${shapes}")
endif()

# --out names the file; a missing scene is bad input (2), named in the message.
execute_process(COMMAND ${CDEM} shapes ${OUT}/no_such_scene.toml --out ${OUT}/x.json
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "no_such_scene.toml")
  message(FATAL_ERROR "a missing scene gave exit code ${rc} and:\n${err}\nexpected 2 and its name")
endif()
execute_process(COMMAND ${CDEM} shapes ${SCENE} --out ${OUT}/named/shapes.json
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/named/shapes.json)
  message(FATAL_ERROR "cdem shapes --out wrote no ${OUT}/named/shapes.json (${rc}):\n${err}")
endif()
message(STATUS "shapes.json: closed forms hold; report.json has the same table")
