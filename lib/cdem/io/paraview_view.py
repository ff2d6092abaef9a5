# Shows a cdem series of compact frames in ParaView (5.11 or later): every particle as its
# shape's surface, turned by its orientation and moved to its centre.
#
#   paraview --script=view.py          the window (give the script's path from anywhere)
#   pvbatch view.py --png frame.png    the last frame as an image, without a window
#
# A compact frame holds one point per particle (id, shape, orientation as a quaternion
# w x y z, velocity, ...); shapes.vtp holds each shape's surface once, in its principal
# frame. For each shape a Threshold picks its particles, and a "3D Glyphs" display draws the
# shape's surface at each of them, turned by the quaternion: the GPU does the copies, so a
# frame of many particles stays light to load and to turn.
import os
import sys
import xml.etree.ElementTree as ET

from paraview.simple import *  # noqa: F401,F403 (ParaView's own scripting names)

SERIES = "__SERIES_PVD__"  # the run writes its series' .pvd here
PARTICLES, CONTACTS, WALLS = 0, 1, 2  # the .pvd's parts


def script_folder():
    """The folder of this script, where its series is."""
    if globals().get("__file__"):
        return os.path.dirname(os.path.abspath(__file__))
    # ParaView's GUI runs --script=PATH without __file__: look for PATH on its command line.
    try:
        with open("/proc/self/cmdline", "rb") as f:
            args = [a.decode() for a in f.read().split(b"\0")]
        for i, a in enumerate(args):
            path = a[len("--script="):] if a.startswith("--script=") else (
                args[i + 1] if a == "--script" and i + 1 < len(args) else "")
            if path and os.path.isfile(os.path.join(os.path.dirname(os.path.abspath(path)), SERIES)):
                return os.path.dirname(os.path.abspath(path))
    except OSError:
        pass
    if os.path.isfile(SERIES):
        return os.getcwd()
    raise RuntimeError("cannot tell which folder holds %s: run ParaView there, or give "
                       "show_series(folder=...)" % SERIES)


def series_parts(pvd):
    """{part: [file, ...]} of a .pvd, in time order, the files relative to its folder."""
    parts = {}
    for entry in ET.parse(pvd).getroot().iter("DataSet"):
        parts.setdefault(int(entry.get("part", "0")), []).append(entry.get("file"))
    return parts


def glyph_by_shape(particles, shapes, view):
    """One '3D Glyphs' display per shape of shapes.vtp: [(shape, surface, picked, display)]."""
    shapes.UpdatePipeline()
    low, high = shapes.CellData["shape"].GetRange()
    glyphs = []
    for s in range(int(low), int(high) + 1):
        # Half-integer bounds: the shape index is exact, so nothing else falls between.
        surface = ExtractSurface(
            registrationName="shape %d surface" % s,
            Input=Threshold(registrationName="shape %d cells" % s, Input=shapes,
                            Scalars=["CELLS", "shape"], LowerThreshold=s - 0.5,
                            UpperThreshold=s + 0.5))
        picked = Threshold(registrationName="shape %d" % s, Input=particles,
                           Scalars=["POINTS", "shape"], LowerThreshold=s - 0.5,
                           UpperThreshold=s + 0.5)
        display = Show(picked, view)
        display.SetRepresentationType("3D Glyphs")
        display.GlyphType = surface
        display.Orient = 1
        display.OrientationMode = "Quaternion"  # w x y z, the frames' order
        display.SelectOrientationVectors = "orientation"
        display.Scaling = 0  # the surfaces are in metres already
        glyphs.append((s, surface, picked, display))
    return glyphs


def show_series(folder=None, series=SERIES, view=None, color_by="velocity"):
    """Opens the series in `folder` (the script's own by default) and shows its particles as
    their shapes, the walls faint and the contacts hidden. `color_by`: a point field of the
    frames (velocity, coordination, shape, ...), or None for one colour. Returns a dict of
    the view, the readers and the glyphs."""
    folder = folder or script_folder()
    view = view or GetActiveViewOrCreate("RenderView")
    parts = series_parts(os.path.join(folder, series))
    paths = lambda part: [os.path.join(folder, f) for f in parts.get(part, [])]
    particles = XMLPolyDataReader(registrationName="particles", FileName=paths(PARTICLES))
    shapes = XMLPolyDataReader(registrationName="shapes",
                               FileName=[os.path.join(folder, "shapes.vtp")])
    Hide(shapes, view)
    out = {"view": view, "particles": particles, "shapes": shapes,
           "glyphs": glyph_by_shape(particles, shapes, view)}
    if color_by:
        for _, _, _, display in out["glyphs"]:
            ColorBy(display, ("POINTS", color_by))
        if out["glyphs"]:
            color_range_of_series(out, color_by)
            out["glyphs"][0][3].SetScalarBarVisibility(view, True)
    if paths(CONTACTS):
        out["contacts"] = XMLPolyDataReader(registrationName="contacts", FileName=paths(CONTACTS))
    if paths(WALLS):
        walls = paths(WALLS)  # one file, or with moving walls one a frame
        out["walls"] = XMLPolyDataReader(registrationName="walls", FileName=walls if len(set(walls)) > 1 else walls[:1])
        Show(out["walls"], view).Opacity = 0.25
    # From the side and above (gravity is -z), fitted to what is shown.
    view.CameraFocalPoint, view.CameraPosition, view.CameraViewUp = [0, 0, 0], [1, -2, 1.2], [0, 0, 1]
    view.ResetCamera()
    return out


def frame_times(source):
    """The times (s) of a reader's frames."""
    times = source.TimestepValues  # a number when there is one frame
    return [times] if isinstance(times, (int, float)) else list(times or [])


def color_range_of_series(shown, color_by):
    """Fixes the colour scale to `color_by`'s range over the first and the last frame, rather
    than the first alone (often at rest); a field without spread there is left to ParaView."""
    times = frame_times(shown["particles"]) or [0.0]
    low, high = float("inf"), float("-inf")
    for t in (times[0], times[-1]):
        shown["particles"].UpdatePipeline(t)
        a, b = shown["particles"].PointData[color_by].GetRange(-1)  # -1: the magnitude
        low, high = min(low, a), max(high, b)
    if high > low:
        lut = GetColorTransferFunction(color_by)
        lut.AutomaticRescaleRangeMode = "Never"
        lut.RescaleTransferFunction(low, high)


def main(argv):
    shown = show_series()
    print("cdem: %s, %d shapes" % (os.path.join(script_folder(), SERIES), len(shown["glyphs"])))
    if "--png" in argv:
        # pvbatch: the last frame. (In the GUI the time controls pick the frame; setting the
        # animation's time from a --script hangs ParaView 5.11 there.)
        shown["view"].ViewTime = (frame_times(shown["particles"]) or [0.0])[-1]
        Render(shown["view"])
        SaveScreenshot(argv[argv.index("--png") + 1], shown["view"], ImageResolution=[1280, 960])
    else:
        Render(shown["view"])


if __name__ == "__main__":
    main(sys.argv[1:] if hasattr(sys, "argv") else [])
