#!/usr/bin/env python3
"""Reads every VTK file that write_vtk_cases wrote into DIR with VTK's own XML readers and checks
it against DIR/manifest.json (values taken from the model's API): counts, cell types, array names,
components and types, values, block areas and volumes as VTK computes them, polyhedron faces
closed and outward, the collections' entries. Any error VTK reports fails the test.
Usage: check_vtk.py DIR"""

import json
import math
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow
from vtkmodules.vtkFiltersVerdict import vtkCellSizeFilter
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader

VTK_POLYGON, VTK_POLYHEDRON, VTK_VERTEX, VTK_LINE = 7, 42, 1, 3
VTK_TYPES = {"Float32": 10, "Float64": 11}  # VTK_FLOAT, VTK_DOUBLE

failures = []
checks = 0


def check(ok, what):
    global checks
    checks += 1
    if not ok:
        failures.append(what)
    return ok


log = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(log)


def read(path):
    """The dataset in `path`, read by VTK's XML reader; VTK's errors and warnings fail."""
    reader = vtkXMLUnstructuredGridReader() if path.endswith(".vtu") else vtkXMLPolyDataReader()
    events = []
    reader.AddObserver("ErrorEvent", lambda *_: events.append("error"))
    reader.AddObserver("WarningEvent", lambda *_: events.append("warning"))
    before = len(log.GetOutput())
    reader.SetFileName(path)
    reader.Update()
    text = log.GetOutput()[before:]
    check(not events and not text.strip(), f"{path}: VTK reported {events} {text.strip()[:500]}")
    return reader.GetOutput()


def header(path):
    """The root element's attributes and whether any array is appended (read as bytes)."""
    with open(path, "rb") as f:
        head = f.read(4096).decode("latin-1")
        f.seek(0)
        whole = f.read()
    root = head[head.index("<VTKFile"):]
    root = root[: root.index(">")]
    attrs = dict(kv.split("=", 1) for kv in root.split()[1:])
    attrs = {k: v.strip('"') for k, v in attrs.items()}
    return attrs, b'format="appended"' in whole


def check_encoding(entry, path):
    attrs, appended = header(path)
    expected_order = "LittleEndian" if sys.byteorder == "little" else "BigEndian"
    check(attrs.get("byte_order") == expected_order, f"{path}: byte_order {attrs}")
    check(attrs.get("header_type") == "UInt64", f"{path}: header_type {attrs}")
    check(appended == entry["binary"], f"{path}: appended {appended}, expected {entry['binary']}")


def array(data, name, components, path, vtk_type=None):
    a = data.GetArray(name)
    if not check(a is not None, f"{path}: no array {name}"):
        return None
    check(a.GetNumberOfComponents() == components,
          f"{path}: {name} has {a.GetNumberOfComponents()} components, expected {components}")
    if vtk_type is not None:
        check(a.GetDataType() == vtk_type, f"{path}: {name} type {a.GetDataTypeAsString()}")
    return a


def values(a, n):
    c = a.GetNumberOfComponents()
    return [a.GetTuple(i) if c > 1 else a.GetTuple1(i) for i in range(n)]


def exact(a, expected, name, path):
    """Values stored losslessly (shortest round-trip text, or raw bytes) must read back equal."""
    got = values(a, len(expected))
    check(a.GetNumberOfTuples() == len(expected),
          f"{path}: {name} has {a.GetNumberOfTuples()} tuples, expected {len(expected)}")
    bad = [i for i, (g, e) in enumerate(zip(got, expected))
           if (list(g) if isinstance(g, tuple) else [g]) != (e if isinstance(e, list) else [e])]
    check(not bad, f"{path}: {name} differs at {bad[:5]}: {[got[i] for i in bad[:2]]} vs "
          f"{[expected[i] for i in bad[:2]]}")


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def norm(a):
    return math.sqrt(dot(a, a))


def check_polyhedron(cell, pts, volume, path, i):
    """Closed (every directed edge met once, its reverse once) and outward (positive divergence
    volume equal to the model's); VTK's faces come from the file's faces stream."""
    edges = set()
    six_v = 0.0
    for f in range(cell.GetNumberOfFaces()):
        face = cell.GetFace(f)
        ids = [face.GetPointId(k) for k in range(face.GetNumberOfPoints())]
        for k in range(len(ids)):
            edge = (ids[k], ids[(k + 1) % len(ids)])
            check(edge not in edges, f"{path}: cell {i}: edge {edge} twice (face orientation)")
            edges.add(edge)
        p = [pts.GetPoint(k) for k in ids]
        for k in range(1, len(p) - 1):
            six_v += dot(p[0], cross(p[k], p[k + 1]))
    check(all((b, a) in edges for a, b in edges), f"{path}: cell {i}: faces do not close")
    # The model's volume and this one are sums of the same vertices' products in another
    # order: they agree to roundoff, 1e-12 of the block's size cubed; 1e-9 leaves margin.
    check(abs(six_v / 6 - volume) <= 1e-9 * max(volume, 1.0),
          f"{path}: cell {i}: faces enclose {six_v / 6}, model volume {volume}")


def check_blocks(e, path):
    check_encoding(e, path)
    grid = read(path)
    n = e["cells"]
    check(grid.GetNumberOfCells() == n, f"{path}: {grid.GetNumberOfCells()} cells, expected {n}")
    check(grid.GetNumberOfPoints() == e["points"],
          f"{path}: {grid.GetNumberOfPoints()} points, expected {e['points']}")
    types = {grid.GetCellType(i) for i in range(grid.GetNumberOfCells())}
    check(types <= {e["cell_type"]}, f"{path}: cell types {types}, expected {e['cell_type']}")
    scalar = VTK_TYPES[e["scalar"]]
    cd, pd = grid.GetCellData(), grid.GetPointData()
    measure_name = "volume_m3" if e["space"] == "3d" else "area_m2"
    for name, comps, kind in [("block_id", 1, None), ("state", 1, None), ("fixed_dofs", 1, None),
                              ("displacement_m", 3, scalar), ("stage_displacement_m", 3, scalar),
                              ("velocity_m_per_s", 3, scalar), ("rotation_rad", 3, scalar),
                              ("angular_velocity_rad_per_s", 3, scalar),
                              (measure_name, 1, VTK_TYPES["Float64"]), ("joint_sets", 1, None)]:
        array(cd, name, comps, path, kind)
    for name in ["block_id", "state", "displacement_m", "velocity_m_per_s", "rotation_rad"]:
        if cd.GetArray(name) is not None:
            exact(cd.GetArray(name), e[name], name, path)
    if cd.GetArray(measure_name) is not None:
        exact(cd.GetArray(measure_name), e["measure"], measure_name, path)
    # VTK's own measure of each cell (polygon area, polyhedron volume).
    size = vtkCellSizeFilter()
    size.SetInputData(grid)
    size.Update()
    sized = size.GetOutput().GetCellData().GetArray("Area" if e["space"] != "3d" else "Volume")
    if check(sized is not None, f"{path}: vtkCellSizeFilter gave no measure"):
        for i in range(min(n, grid.GetNumberOfCells())):
            # Both sum the same vertices' products (triangles, tetrahedra) in another order.
            check(abs(sized.GetTuple1(i) - e["measure"][i]) <= 1e-9 * max(e["measure"][i], 1.0),
                  f"{path}: cell {i}: VTK measure {sized.GetTuple1(i)}, model {e['measure'][i]}")
    pts = grid.GetPoints()
    u = array(pd, "displacement_m", 3, path, scalar)
    for i in range(min(n, grid.GetNumberOfCells())):
        cell = grid.GetCell(i)
        ids = [cell.GetPointId(k) for k in range(cell.GetNumberOfPoints())]
        if e["space"] == "3d":
            check_polyhedron(cell, pts, e["measure"][i], path, i)
        else:
            # Counter-clockwise in (y, z) at x = 0: VTK's polygon normal is +x.
            p = [pts.GetPoint(k) for k in ids]
            check(all(q[0] == 0.0 for q in p), f"{path}: cell {i} not in the x = 0 plane")
            area2 = sum(p[k][1] * p[(k + 1) % len(p)][2] - p[(k + 1) % len(p)][1] * p[k][2]
                        for k in range(len(p)))
            check(abs(area2 / 2 - e["measure"][i]) <= 1e-9 * max(e["measure"][i], 1.0),
                  f"{path}: cell {i}: signed area {area2 / 2}, model {e['measure'][i]}")
        if u is None:
            continue
        # Each vertex moves with its block: u + theta x (p - c), the model's rigid kinematics.
        uc, th, c = e["displacement_m"][i], e["rotation_rad"][i], e["centroid"][i]
        for k in ids:
            p = pts.GetPoint(k)
            rot = cross(th, sub(p, c))
            want = [uc[d] + rot[d] for d in range(3)]
            got = u.GetTuple3(k)
            # float stores 24-bit mantissas: 1e-6 of the motion's scale covers that rounding.
            tol = 1e-6 * (norm(uc) + norm(th) * norm(sub(p, c))) + 1e-300
            check(max(abs(got[d] - want[d]) for d in range(3)) <= tol,
                  f"{path}: vertex {k} of cell {i}: displacement {got}, rigid motion {want}")


def check_points(e, path):
    check_encoding(e, path)
    poly = read(path)
    n = e["points"]
    check(poly.GetNumberOfPoints() == n, f"{path}: {poly.GetNumberOfPoints()} points, want {n}")
    check(poly.GetNumberOfVerts() == n, f"{path}: {poly.GetNumberOfVerts()} vertices, want {n}")
    check(all(poly.GetCellType(i) == VTK_VERTEX for i in range(poly.GetNumberOfCells())),
          f"{path}: not all cells are vertices")
    pd = poly.GetPointData()
    scalar = VTK_TYPES[e["scalar"]]
    got = {}
    for name, comps, kind in [("contact_id", 1, None), ("point_index", 1, None),
                              ("block_i", 1, None), ("block_j", 1, None), ("material", 1, None),
                              ("normal_force_N", 1, scalar), ("shear_force_N", 3, scalar),
                              ("normal_stress_Pa", 1, scalar), ("shear_stress_Pa", 1, scalar),
                              ("area_m2", 1, scalar), ("opening_m", 1, scalar),
                              ("normal", 3, scalar), ("slipping", 1, None), ("broken", 1, None),
                              ("displacement_m", 3, scalar)]:
        a = array(pd, name, comps, path, kind)
        got[name] = values(a, poly.GetNumberOfPoints()) if a is not None else None
    for name in ["contact_id", "point_index", "slipping", "broken", "area_m2"]:
        if got[name] is not None:
            exact(pd.GetArray(name), e[name], name, path)
    positions = [list(poly.GetPoint(i)) for i in range(poly.GetNumberOfPoints())]
    check(positions == e["position"], f"{path}: point positions differ from the model's")
    if any(got[k] is None for k in ["normal_force_N", "normal_stress_Pa", "area_m2"]):
        return
    for i in range(n):
        s, f = got["area_m2"][i], got["normal_force_N"][i]
        if s > 0:  # stress = force / area, to float rounding
            check(abs(got["normal_stress_Pa"][i] - f / s) <= 1e-6 * abs(f / s) + 1e-30,
                  f"{path}: point {i}: stress {got['normal_stress_Pa'][i]} != {f} / {s}")
    if not e["at_rest"]:
        return
    # At rest the fixed base carries every free block: the points' forces on the blocks above
    # it add up to minus their weight. relax() stops when each block's unbalanced force is
    # below 1e-5 of the mean block weight: over a few blocks 1e-3 of the weight is ample.
    base, total = e["base_block"], [0.0, 0.0, 0.0]
    for i in range(n):
        bi, bj = got["block_i"][i], got["block_j"][i]
        if base not in (bi, bj):
            continue
        nrm, fs = got["normal"][i], got["shear_force_N"][i]
        on_j = [got["normal_force_N"][i] * nrm[d] + fs[d] for d in range(3)]
        sign = 1.0 if bi == base else -1.0
        total = [total[d] + sign * on_j[d] for d in range(3)]
        check(got["normal_force_N"][i] > 0, f"{path}: point {i} on the base is not in compression")
    w = e["free_weight_N"]
    check(max(abs(total[d] + w[d]) for d in range(3)) <= 1e-3 * norm(w),
          f"{path}: base carries {total}, free blocks weigh {w}")


def check_faces(e, path):
    check_encoding(e, path)
    poly = read(path)
    n = e["cells"]
    is3d = e["space"] == "3d"
    count = poly.GetNumberOfPolys() if is3d else poly.GetNumberOfLines()
    check(count == n and poly.GetNumberOfCells() == n, f"{path}: {count} faces, expected {n}")
    # vtkPolyData names a polygon cell by its size: triangle (5), quad (9), polygon (7).
    want = {5, 7, 9} if is3d else {VTK_LINE}
    got_types = {poly.GetCellType(i) for i in range(poly.GetNumberOfCells())}
    check(got_types <= want, f"{path}: face cell types {got_types}, expected {want}")
    cd = poly.GetCellData()
    for name in ["joint_set", "block_id"]:
        a = array(cd, name, 1, path)
        if a is not None:
            exact(a, e[name], name, path)
    array(poly.GetPointData(), "displacement_m", 3, path)


def check_pvd(e, path, directory):
    root = ET.parse(path).getroot()
    check(root.get("type") == "Collection", f"{path}: root type {root.get('type')}")
    sets = root.findall("./Collection/DataSet")
    steps = [float(d.get("timestep")) for d in sets]
    check(steps == sorted(steps) and len(set(steps)) == len(steps),
          f"{path}: timesteps {steps} not sorted and distinct")
    if e["entries"] is not None:
        check([x["timestep"] for x in e["entries"]] == steps, f"{path}: timesteps {steps}")
        check([x["file"] for x in e["entries"]] == [d.get("file") for d in sets],
              f"{path}: files {[d.get('file') for d in sets]}")
    else:
        check(len(sets) == 3, f"{path}: {len(sets)} entries, expected 3")
    for k, d in enumerate(sets):
        file = os.path.join(os.path.dirname(path), d.get("file"))
        if not check(os.path.exists(file), f"{path}: entry {file} missing"):
            continue
        data = read(file)
        fd = data.GetFieldData()
        t = fd.GetArray("TimeValue")
        check(t is not None and t.GetTuple1(0) == steps[k],
              f"{file}: TimeValue {t.GetTuple1(0) if t else None} != timestep {steps[k]}")
        idx = fd.GetArray("stage_index")
        check(idx is not None and 0 <= idx.GetTuple1(0) < e["stages"], f"{file}: stage_index")
        if e["entries"] is not None:
            check(data.GetNumberOfCells() == e["entries"][k]["cells"],
                  f"{file}: {data.GetNumberOfCells()} cells, expected {e['entries'][k]['cells']}")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: check_vtk.py DIR")
    directory = sys.argv[1]
    with open(os.path.join(directory, "manifest.json")) as f:
        manifest = json.load(f)["files"]
    described = set()
    for e in manifest:
        path = os.path.join(directory, e["path"])
        described.add(os.path.normpath(path))
        if not check(os.path.exists(path), f"{path} was not written"):
            continue
        {"blocks": check_blocks, "points": check_points, "faces": check_faces}.get(
            e["kind"], lambda e, p: check_pvd(e, p, directory))(e, path)
    # Every other dataset written (stage files a collection no longer lists) must load too, and
    # no temporary file may be left behind.
    others = 0
    for dirpath, _, names in os.walk(directory):
        for name in names:
            path = os.path.normpath(os.path.join(dirpath, name))
            check(".tmp." not in name, f"{path}: temporary file left behind")
            if name.endswith((".vtu", ".vtp")) and path not in described:
                others += 1
                check(read(path).GetNumberOfCells() > 0, f"{path}: no cells")
    check(len(manifest) >= 50, f"only {len(manifest)} files described")
    for f in failures[:40]:
        print("FAIL:", f)
    print(f"check_vtk: {len(manifest)} described files and {others} more read with VTK "
          f"{__import__('vtkmodules.vtkCommonCore', fromlist=['x']).vtkVersion.GetVTKVersion()}, "
          f"{checks} checks, {len(failures)} failed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
