# Run by pvbatch for the ctest App.ParaViewShowsCompactFramesAsTheirShapes: the view.py that a
# run wrote beside its compact frames is loaded as ParaView would, and what it draws is
# checked against the same run written with full surfaces.
#
#   pvbatch paraview_check.py COMPACT_DIR FULL_DIR IMAGE_PREFIX
#
# 1. The last compact frame, glyphed by view.py, renders to a non-empty image.
# 2. That image matches the full frame's, drawn with the same camera, to within the pixels of
#    the silhouettes' edges; with the glyphs left unturned it does not (the check can fail).
# 3. The glyphs' volume (each shape's surface as view.py feeds it to its glyphs, times the
#    points that display draws) equals the full frame's surfaces' to float precision, and is
#    below the particles' exact volumes by no more than the inscribed tessellation leaves out.
# Prints the numbers; exits 1 on a failed check.
import importlib.util
import os
import sys
import xml.etree.ElementTree as ET

from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403
from vtkmodules.numpy_interface import dataset_adapter as dsa
from vtkmodules.vtkFiltersCore import vtkMassProperties, vtkTriangleFilter
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy
import numpy as np

compact_dir, full_dir, prefix = sys.argv[1:4]
failures = []


def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)


def last_particles(folder):
    files = [e.get("file") for e in ET.parse(os.path.join(folder, "series.pvd")).getroot().iter("DataSet")
             if e.get("part") == "0"]
    return os.path.join(folder, files[-1])


def volume(polydata):
    """Volume enclosed by a polydata's closed, outward-wound surfaces (divergence theorem)."""
    triangles = vtkTriangleFilter()
    triangles.SetInputData(polydata)
    mass = vtkMassProperties()
    mass.SetInputConnection(triangles.GetOutputPort())
    mass.Update()
    return mass.GetVolume()


def mask(png):
    """Pixels that are not the white background."""
    reader = vtkPNGReader()
    reader.SetFileName(png)
    reader.Update()
    image = reader.GetOutput()
    rgb = vtk_to_numpy(image.GetPointData().GetScalars())[:, :3].astype(int)
    return (np.abs(rgb - 255).max(axis=1) > 40)


spec = importlib.util.spec_from_file_location("view", os.path.join(compact_dir, "view.py"))
view_script = importlib.util.module_from_spec(spec)
spec.loader.exec_module(view_script)  # defines its functions; shows nothing yet

view = CreateView("RenderView")
view.ViewSize = [800, 600]
view.OrientationAxesVisibility = 0
if hasattr(view, "UseColorPaletteForBackground"):
    view.UseColorPaletteForBackground = 0
view.Background = [1, 1, 1]
shown = view_script.show_series(folder=compact_dir, view=view, color_by=None)
Hide(shown["walls"], view)
time = view_script.frame_times(shown["particles"])[-1]
view.ViewTime = time  # the last frame
for _, _, _, display in shown["glyphs"]:
    display.AmbientColor = display.DiffuseColor = [0.2, 0.2, 0.6]
# Looking down at a slant, at the particles only.
view.CameraPosition = [0.06, -0.1, 0.12]
view.CameraFocalPoint = [0, 0, 0.02]
view.CameraViewUp = [0, 0, 1]
ResetCamera(view)
Render(view)
SaveScreenshot(prefix + "_compact.png", view, ImageResolution=[800, 600])
compact = mask(prefix + "_compact.png")
check(compact.mean() > 0.02, "compact frame drawn: %.1f %% of the pixels are particles" % (100 * compact.mean()))

# The same particles from the full frame, with the same camera and colour.
for _, _, picked, _ in shown["glyphs"]:
    Hide(picked, view)
full_reader = XMLPolyDataReader(registrationName="full frame", FileName=[last_particles(full_dir)])
full_display = Show(full_reader, view)
full_display.ColorArrayName = ['POINTS', '']
full_display.AmbientColor = full_display.DiffuseColor = [0.2, 0.2, 0.6]
Render(view)
SaveScreenshot(prefix + "_full.png", view, ImageResolution=[800, 600])
full = mask(prefix + "_full.png")
either = np.logical_or(compact, full).sum()
differ = np.logical_xor(compact, full).sum() / either
# Both draw the same triangles; only anti-aliased edge pixels may fall either side.
check(differ < 0.01, "compact and full images differ in %.3f %% of the particles' pixels (< 1 %%)" % (100 * differ))

# The same glyphs not turned: the comparison must see that.
Hide(full_reader, view)
for _, _, picked, display in shown["glyphs"]:
    Show(picked, view)
    display.Orient = 0
Render(view)
SaveScreenshot(prefix + "_unturned.png", view, ImageResolution=[800, 600])
unturned = mask(prefix + "_unturned.png")
differ_unturned = np.logical_xor(unturned, full).sum() / np.logical_or(unturned, full).sum()
check(differ_unturned > 0.1, "unturned glyphs differ in %.1f %% (> 10 %%: the image check can fail)" % (100 * differ_unturned))

# Volumes.
glyph_volume = 0.0
drawn = 0
for shape, surface, picked, _ in shown["glyphs"]:
    surface.UpdatePipeline(time)
    picked.UpdatePipeline(time)
    points = servermanager.Fetch(picked).GetNumberOfPoints()
    glyph_volume += points * volume(servermanager.Fetch(surface))
    drawn += points
full_reader.UpdatePipeline()
full_data = servermanager.Fetch(full_reader)
full_volume = volume(full_data)
ids = dsa.WrapDataObject(full_data).CellData["id"]
shape_of = dsa.WrapDataObject(full_data).CellData["shape"]
particles = {int(i): int(s) for i, s in zip(ids, shape_of)}
shapes_data = dsa.WrapDataObject(servermanager.Fetch(shown["shapes"]))
exact = {int(s): float(v) for s, v in zip(shapes_data.CellData["shape"], shapes_data.CellData["volume"])}
exact_volume = sum(exact[s] for s in particles.values())
check(drawn == len(particles), "%d glyphs drawn for the full frame's %d particles" % (drawn, len(particles)))
check(abs(glyph_volume / full_volume - 1) < 1e-5,
      "glyph volume %.6e m^3, full frame's %.6e m^3 (equal to 1e-5: float coordinates)" % (glyph_volume, full_volume))
# The surfaces are inscribed in their bodies, so the glyphs hold less than the particles, by
# at most the coarsest tessellation's share: a sphere's 320-triangle icosphere leaves out
# 3.4 % of its ball; the polyhedra lose only their rounded edges' slivers (~1e-4).
deficit = 1 - glyph_volume / exact_volume
check(0 < deficit < 0.035,
      "glyph volume %.4f %% below the particles' exact %.6e m^3 (inscribed surfaces: 0 to 3.5 %%)"
      % (100 * deficit, exact_volume))

print("%d checks failed" % len(failures) if failures else "all checks passed")
sys.stdout.flush()
# pvbatch 5.11 can crash while tearing down the views after the script; skip that.
os._exit(1 if failures else 0)
