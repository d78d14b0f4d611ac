"""Writes the CAD test parts in tests/data/cad/ with third-party CAD writers, and beside
each a CSV of the same part as dense points (mm) from its analytic definition.

    python3 -m venv venv && venv/bin/pip install ezdxf==1.4.5 build123d==0.14.0
    venv/bin/python tests/data/cad/make_fixtures.py

R_RELEASED is the released radius of a 90° bend of the default wire (galvanised steel
1.6 mm) on the default machine: R·(commanded/turn) = 10.8 mm × 95.475°/90°.
"""
import math
import os

import ezdxf
from build123d import (Circle, Edge, FilletPolyline, Helix, Plane, Spline, Vector,
                       export_step, sweep)

HERE = os.path.dirname(os.path.abspath(__file__))
R_RELEASED = 10.8 * 95.475 / 90.0
WIRE_RADIUS = 0.8


def out(name):
    return os.path.join(HERE, name)


def write_csv(name, points):
    with open(out(name), "w") as f:
        f.write("x,y,z\n")
        for p in points:
            f.write("%.9f,%.9f,%.9f\n" % tuple(p))


def line(a, b, step=1.0):
    n = max(1, int(math.ceil(math.dist(a, b) / step)))
    return [tuple(a[k] + (b[k] - a[k]) * i / n for k in range(3)) for i in range(n + 1)]


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def unit(a):
    n = math.sqrt(sum(x * x for x in a))
    return tuple(x / n for x in a)


def filleted(corners, radius, chord=1e-4):
    """Dense points of a polyline whose corners are rounded by tangent arcs."""
    pts = [corners[0]]
    for i in range(1, len(corners) - 1):
        a, v, b = corners[i - 1], corners[i], corners[i + 1]
        u1, u2 = unit(sub(v, a)), unit(sub(b, v))
        turn = math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(u1, u2)))))
        setback = radius * math.tan(turn / 2)
        t1 = tuple(v[k] - u1[k] * setback for k in range(3))
        t2 = tuple(v[k] + u2[k] * setback for k in range(3))
        bis = unit(tuple(u2[k] - u1[k] for k in range(3)))
        centre = tuple(v[k] + bis[k] * radius / math.cos(turn / 2) for k in range(3))
        pts += line(pts[-1], t1)[1:]
        e1 = unit(sub(t1, centre))
        e2 = unit(sub(t2, centre))
        n = max(2, int(math.ceil(turn / (2 * math.acos(1 - chord / radius)))))
        for j in range(1, n + 1):
            s = j / n
            w1 = math.sin((1 - s) * turn) / math.sin(turn)
            w2 = math.sin(s * turn) / math.sin(turn)
            pts.append(tuple(centre[k] + radius * (w1 * e1[k] + w2 * e2[k]) for k in range(3)))
    pts += line(pts[-1], corners[-1])[1:]
    return pts


def bulge_polyline():
    """A flat bracket: LWPOLYLINE with bulge fillets of the released radius."""
    corners = [(0, 0, 0), (70, 0, 0), (70, 45, 0), (130, 45, 0), (130, 0, 0), (180, 0, 0)]
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4  # millimetres
    msp = doc.modelspace()
    rows = [(corners[0][0], corners[0][1], 0.0)]
    for i in range(1, len(corners) - 1):
        a, v, b = corners[i - 1], corners[i], corners[i + 1]
        u1, u2 = unit(sub(v, a)), unit(sub(b, v))
        cross = u1[0] * u2[1] - u1[1] * u2[0]
        turn = math.acos(sum(x * y for x, y in zip(u1, u2)))
        setback = R_RELEASED * math.tan(turn / 2)
        t1 = (v[0] - u1[0] * setback, v[1] - u1[1] * setback)
        t2 = (v[0] + u2[0] * setback, v[1] + u2[1] * setback)
        bulge = math.copysign(math.tan(turn / 4), cross)
        rows.append((t1[0], t1[1], bulge))
        rows.append((t2[0], t2[1], 0.0))
    rows.append((corners[-1][0], corners[-1][1], 0.0))
    msp.add_lwpolyline(rows, format="xyb", dxfattribs={"layer": "WIRE"})
    msp.add_line((0, -20), (180, -20), dxfattribs={"layer": "DIMENSIONS"})
    doc.saveas(out("bracket_bulge.dxf"))
    write_csv("bracket_bulge.csv", filleted(corners, R_RELEASED))


CHAIR = [(0, 0, 0), (0, 60, 0), (40, 60, 0), (40, 60, 50), (40, 0, 50), (0, 0, 50)]


def polyline_3d():
    """The chair as a 3D POLYLINE (sharp corners), in inches."""
    doc = ezdxf.new("R2000")
    doc.header["$INSUNITS"] = 1  # inches
    msp = doc.modelspace()
    msp.add_polyline3d([tuple(c / 25.4 for c in p) for p in CHAIR])
    doc.saveas(out("chair_polyline3d.dxf"))
    pts = [CHAIR[0]]
    for a, b in zip(CHAIR, CHAIR[1:]):
        pts += line(a, b)[1:]
    write_csv("chair_polyline3d.csv", pts)


S_CONTROL = [(0, 0, 0), (40, 0, 0), (60, 40, 0), (20, 60, 0), (40, 100, 0), (80, 100, 0)]


def spline_s():
    """An S as a cubic DXF SPLINE (control points, clamped knots)."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    spline = msp.add_open_spline(S_CONTROL, degree=3)
    doc.saveas(out("s_spline.dxf"))
    write_csv("s_spline.csv", [tuple(p) for p in spline.construction_tool().approximate(segments=4000)])


def spline_s_binary():
    """The same S as a binary DXF (its CSV is s_spline.csv)."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    doc.modelspace().add_open_spline(S_CONTROL, degree=3)
    doc.saveas(out("s_spline_binary.dxf"), fmt="bin")


BRACKET3D = [(0, 0, 0), (60, 0, 0), (60, 50, 0), (60, 50, 40), (110, 50, 40)]


def step_bracket():
    """A 3D bracket swept as a solid: cylinders and tori of the released radius."""
    path = FilletPolyline(*BRACKET3D, radius=R_RELEASED)
    start = path.edges()[0]
    profile = Plane(origin=start @ 0, z_dir=start % 0) * Circle(WIRE_RADIUS)
    export_step(sweep(profile, path), out("bracket_sweep.step"))
    write_csv("bracket_sweep.csv", filleted(BRACKET3D, R_RELEASED))


HELIX = dict(pitch=14.0, height=28.0, radius=30.0)


def step_helix():
    """A two-turn helix of radius 30 mm and pitch 14 mm swept as a solid."""
    helix = Helix(**HELIX)
    profile = Plane(origin=helix @ 0, z_dir=helix % 0) * Circle(WIRE_RADIUS)
    export_step(sweep(profile, helix, is_frenet=True), out("helix_sweep.step"))
    n = 4000
    turns = HELIX["height"] / HELIX["pitch"]
    pts = []
    for i in range(n + 1):
        a = 2 * math.pi * turns * i / n
        pts.append((HELIX["radius"] * math.cos(a), HELIX["radius"] * math.sin(a), HELIX["pitch"] * a / (2 * math.pi)))
    write_csv("helix_sweep.csv", pts)


CURVE_POINTS = [(0, 0, 0), (40, 10, 0), (80, 0, 20), (120, 20, 30), (150, 60, 30)]


def step_bspline():
    """A 3D curve alone: a B-spline edge through five points."""
    edge = Spline(*[Vector(*p) for p in CURVE_POINTS])
    export_step(edge, out("curve_bspline.step"))
    n = 4000
    write_csv("curve_bspline.csv", [tuple(edge @ (i / n)) for i in range(n + 1)])


HOOK_SVG = """<?xml version="1.0" encoding="UTF-8"?>
<!-- Inkscape-style: a mm page, the part in a translated and rotated layer group -->
<svg xmlns="http://www.w3.org/2000/svg" width="150mm" height="100mm" viewBox="0 0 150 100">
  <g id="layer1" transform="translate(20 80)">
    <g transform="rotate(-30)">
      <path id="hook" d="M 0 0 H 60 A %(r).6f %(r).6f 0 0 0 %(x).6f %(y).6f V -50"
            fill="none" stroke="#000" stroke-width="1.6"/>
    </g>
  </g>
  <text x="5" y="95">hook, drawn with the released radius</text>
</svg>
"""


def svg_hook():
    """A hook as an SVG path with an arc, under nested transforms, in a mm viewBox."""
    r = R_RELEASED
    with open(out("hook_arc.svg"), "w") as f:
        f.write(HOOK_SVG % dict(r=r, x=60 + r, y=-r))
    local = line((0, 0, 0), (60, 0, 0))
    n = 2000
    for i in range(1, n + 1):
        a = math.pi / 2 * (1 - i / n)
        local.append((60 + r * math.cos(a), -r + r * math.sin(a), 0))
    local += line(local[-1], (60 + r, -50, 0))[1:]
    c, s_ = math.cos(math.radians(-30)), math.sin(math.radians(-30))
    page = [(20 + c * x - s_ * y, 80 + s_ * x + c * y) for x, y, _ in local]
    write_csv("hook_arc.csv", [(x, -y, 0.0) for x, y in page])


FRAME_PX = [(20, 20), (300, 20), (300, 200), (20, 200)]


def svg_polygon():
    """A rectangular frame as an SVG polygon on a page in CSS pixels (96 per inch)."""
    pts = " ".join("%d,%d" % p for p in FRAME_PX)
    with open(out("frame_polygon.svg"), "w") as f:
        f.write('<svg xmlns="http://www.w3.org/2000/svg" width="400" height="300">\n'
                '  <polygon id="frame" points="%s" fill="none" stroke="black"/>\n</svg>\n' % pts)
    mm = [(x * 25.4 / 96, -y * 25.4 / 96, 0.0) for x, y in FRAME_PX + FRAME_PX[:1]]
    dense = [mm[0]]
    for a, b in zip(mm, mm[1:]):
        dense += line(a, b)[1:]
    write_csv("frame_polygon.csv", dense)


def unsupported_text():
    """A wire with a TEXT label on the same layer: refused, the TEXT named."""
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    msp.add_line((0, 0), (100, 0))
    msp.add_text("wire", dxfattribs={"insert": (10, 5), "height": 3})
    doc.saveas(out("with_text.dxf"))


if __name__ == "__main__":
    unsupported_text()
    svg_hook()
    svg_polygon()
    bulge_polyline()
    polyline_3d()
    spline_s()
    spline_s_binary()
    step_bracket()
    step_helix()
    step_bspline()
