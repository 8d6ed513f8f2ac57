#!/usr/bin/env python3
"""Reads sphmc's VTK snapshots back with independent readers and checks every value.

Usage: check_vtk.py DIR

DIR is written by crates/orchestrator/tests/vtk_readback.rs: `expected.json` (the lattice
spacing, the prefix, the snapshot times and the single-file name), `single.vtu` (written by
`write_vtu`) and a series `PREFIX.pvd` + `PREFIX_0000k.vtu` (written by `SnapshotSeries`).

The expected field values are not read from any file: they are recomputed here from the same
closed-form formulas of the creation index k and the lattice position that the Rust test uses
(see `expected_fields`), on a lattice rebuilt here from docs/validation.md §1.2. Keep the two in step.

Readers:
  1. meshio (required): points, VERTEX cells, every point-data array and its components.
  2. xml.etree + base64 (Python's standard library): the byte-count header of every binary
     DataArray equals the decoded length and NumberOfComponents x points x type size; the .pvd
     collection's DataSet list.
  3. VTK's own vtkXMLUnstructuredGridReader (the reader ParaView uses for .vtu), only when the
     `vtk` package is importable; reported as skipped otherwise.

Exit status: 0 all checks passed; 1 a check failed; 3 meshio or numpy is not installed.
"""

import base64
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

try:
    import numpy as np
    import meshio
except ImportError as e:  # pragma: no cover - reported to the Rust test
    print(
        f"check_vtk.py: {e}; install the readers with "
        "`python3 -m pip install meshio numpy` (or set SPHMC_PYTHON to a Python that has them)",
        file=sys.stderr,
    )
    sys.exit(3)

# Name -> number of components, and the VTK scalar type written.
FIELDS = {
    "damage": (1, "Float64"),
    "d_brittle": (1, "Float64"),
    "d_ductile": (1, "Float64"),
    "eroded": (1, "UInt8"),
    "id": (1, "Int64"),
    "mass": (1, "Float64"),
    "density": (1, "Float64"),
    "smoothing_length": (1, "Float64"),
    "specific_internal_energy": (1, "Float64"),
    "velocity": (3, "Float64"),
    "stress": (9, "Float64"),
    "pressure": (1, "Float64"),
    "von_mises": (1, "Float64"),
    "reference_position": (3, "Float64"),
}
TYPE_SIZE = {"Float64": 8, "Int64": 8, "UInt8": 1, "UInt64": 8, "UInt32": 4}
VTK_VERTEX = 1

failures = []


def check(ok, message):
    if not ok:
        failures.append(message)
    return ok


def paper_disc(dx):
    """Lattice centres of docs/validation.md §1.2: z outermost, then y, then x; kept inside r = 20 dx."""
    r = 20.0 * dx
    pts = []
    for k in range(-20, 20):
        for j in range(8):
            for i in range(-20, 20):
                x, y, z = (i + 0.5) * dx, (j + 0.5 - 4.0) * dx, (k + 0.5) * dx
                if x * x + z * z < r * r:
                    pts.append((x, y, z))
    return np.array(pts)


def expected_fields(x0, dx, snapshot):
    """The values the Rust test sets, as functions of the creation index k (same formulas)."""
    n = len(x0)
    k = np.arange(n)
    d_brittle = (k % 11) / 10.0
    if snapshot == 1:
        # The second snapshot has a vertical crack through the two central columns.
        d_brittle = np.where(np.abs(x0[:, 0]) < dx, 1.0, 0.0)
    d_ductile = (k % 7) / 6.0
    sigma = np.stack(
        [-1e3 * k, 2e3 * k, 5e2 * k, 3.0 + k % 4, -(k % 5.0), np.full(n, 7.0)], axis=1
    )
    xx, yy, zz, xy, yz, xz = sigma.T
    full = np.stack([xx, xy, xz, xy, yy, yz, xz, yz, zz], axis=1)
    mean = (xx + yy + zz) / 3.0
    dev2 = (xx - mean) ** 2 + (yy - mean) ** 2 + (zz - mean) ** 2 + 2 * (xy**2 + yz**2 + xz**2)
    x = x0.copy()
    x[:, 2] = x0[:, 2] - 1e-4 * (k % 10)
    return x, {
        "damage": np.maximum(d_brittle, d_ductile),
        "d_brittle": d_brittle,
        "d_ductile": d_ductile,
        "eroded": (k % 9 == 0).astype(np.uint8),
        "id": k,
        "mass": 2400.0 * dx * dx * dx * (1.0 + (k % 13) / 100.0),
        "density": 2400.0 + (k % 17),
        "smoothing_length": dx * (1.0 + (k % 3) / 10.0),
        "specific_internal_energy": 0.5 * k,
        "velocity": np.stack([1e-3 * k, -(2e-3 * k), np.full(n, 15.0)], axis=1),
        "stress": full,
        # p = -tr(sigma)/3; von Mises = sqrt(3 J2) = sqrt(3/2 s:s).
        "pressure": -mean,
        "von_mises": np.sqrt(1.5 * dev2),
        "reference_position": x0,
    }


# Stored values must come back bit for bit; the two derived ones are computed in another
# order here, so they are compared to a few ulps of the stress scale.
DERIVED = {"pressure", "von_mises"}


def compare(label, name, got, want):
    got = np.asarray(got)
    want = np.asarray(want)
    if not check(got.shape == want.shape, f"{label}: {name} shape {got.shape}, want {want.shape}"):
        return
    if name in DERIVED:
        scale = max(1.0, float(np.max(np.abs(want))))
        err = float(np.max(np.abs(got - want))) / scale
        check(err < 1e-14, f"{label}: {name} differs by {err:.3g} (relative to max |value|)")
    else:
        bad = np.flatnonzero((got != want).reshape(len(got), -1).any(axis=1))
        check(
            bad.size == 0,
            f"{label}: {name} differs at {bad.size} particles, first k = "
            f"{bad[:3].tolist()}: got {got[bad[:1]].tolist()}, want {want[bad[:1]].tolist()}",
        )


def check_with_meshio(path, x, fields, time):
    label = f"meshio {os.path.basename(path)}"
    mesh = meshio.read(path)
    n = len(x)
    check(mesh.points.shape == (n, 3), f"{label}: points {mesh.points.shape}, want ({n}, 3)")
    compare(label, "points", mesh.points, x)
    check(
        [c.type for c in mesh.cells] == ["vertex"],
        f"{label}: cell blocks {[c.type for c in mesh.cells]}, want one 'vertex' block",
    )
    if mesh.cells:
        compare(label, "connectivity", mesh.cells[0].data.ravel(), np.arange(n))
    for name, (nc, _) in FIELDS.items():
        if not check(name in mesh.point_data, f"{label}: point data '{name}' missing"):
            continue
        got = mesh.point_data[name]
        want_shape = (n,) if nc == 1 else (n, nc)
        if not check(got.shape == want_shape, f"{label}: {name} shape {got.shape}, want {want_shape}"):
            continue
        compare(label, name, got, fields[name])
    extra = set(mesh.point_data) - set(FIELDS)
    check(not extra, f"{label}: unexpected point data {sorted(extra)}")
    if time is None:
        check("TimeValue" not in mesh.field_data, f"{label}: TimeValue present in a single file")
    else:
        tv = mesh.field_data.get("TimeValue")
        check(
            tv is not None and float(np.ravel(tv)[0]) == time,
            f"{label}: TimeValue {tv}, want {time}",
        )


def check_raw_xml(path, n):
    """Decodes every binary DataArray with the standard library and checks its header."""
    label = f"xml {os.path.basename(path)}"
    root = ET.parse(path).getroot()
    check(root.get("type") == "UnstructuredGrid", f"{label}: type {root.get('type')}")
    check(root.get("version") == "1.0", f"{label}: version {root.get('version')}")
    check(root.get("byte_order") == "LittleEndian", f"{label}: byte_order {root.get('byte_order')}")
    header = root.get("header_type")
    check(header == "UInt64", f"{label}: header_type {header}")
    piece = root.find("UnstructuredGrid/Piece")
    check(int(piece.get("NumberOfPoints")) == n, f"{label}: NumberOfPoints")
    check(int(piece.get("NumberOfCells")) == n, f"{label}: NumberOfCells")
    expected_types = dict(FIELDS)
    expected_types.update(
        {"Points": (3, "Float64"), "connectivity": (1, "Int64"), "offsets": (1, "Int64"),
         "types": (1, "UInt8")}
    )
    seen = set()
    for da in piece.iter("DataArray"):
        name = da.get("Name")
        seen.add(name)
        nc = int(da.get("NumberOfComponents", "1"))
        if name in expected_types:
            check((nc, da.get("type")) == expected_types[name],
                  f"{label}: {name} is {nc} x {da.get('type')}, want {expected_types[name]}")
        check(da.get("format") == "binary", f"{label}: {name} format {da.get('format')}")
        raw = base64.b64decode(da.text.strip(), validate=True)
        count = int.from_bytes(raw[:8], "little")
        want = nc * n * TYPE_SIZE[da.get("type")]
        check(count == want, f"{label}: {name} header says {count} bytes, want {want}")
        check(len(raw) == 8 + count, f"{label}: {name} decodes to {len(raw)} bytes, want {8 + count}")
        if name == "offsets":
            got = np.frombuffer(raw[8:], "<i8")
            check(np.array_equal(got, np.arange(1, n + 1)), f"{label}: offsets are not 1..=n")
        if name == "types":
            check(set(raw[8:]) <= {VTK_VERTEX}, f"{label}: cell types other than VTK_VERTEX")
    check(seen >= set(expected_types), f"{label}: missing arrays {sorted(set(expected_types) - seen)}")


def check_with_vtk(path, x, fields, time):
    """VTK's XML reader (ParaView's), when installed. Returns False when VTK is missing."""
    try:
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
        from vtkmodules.util.numpy_support import vtk_to_numpy
    except ImportError:
        return False
    label = f"vtk {os.path.basename(path)}"
    messages = []
    reader = vtkXMLUnstructuredGridReader()
    for event in ("ErrorEvent", "WarningEvent"):
        reader.AddObserver(event, lambda obj, ev: messages.append(ev))
    reader.SetFileName(path)
    reader.Update()
    check(not messages, f"{label}: reader reported {messages}")
    grid = reader.GetOutput()
    n = len(x)
    check(grid.GetNumberOfPoints() == n, f"{label}: {grid.GetNumberOfPoints()} points, want {n}")
    check(grid.GetNumberOfCells() == n, f"{label}: {grid.GetNumberOfCells()} cells, want {n}")
    if grid.GetNumberOfCells() == n:
        types = {grid.GetCellType(i) for i in range(n)}
        check(types == {VTK_VERTEX}, f"{label}: cell types {types}")
    compare(label, "points", vtk_to_numpy(grid.GetPoints().GetData()), x)
    pd = grid.GetPointData()
    for name, (nc, _) in FIELDS.items():
        arr = pd.GetArray(name)
        if not check(arr is not None, f"{label}: point data '{name}' missing"):
            continue
        check(arr.GetNumberOfComponents() == nc, f"{label}: {name} has {arr.GetNumberOfComponents()} components")
        compare(label, name, vtk_to_numpy(arr), fields[name])
    check(pd.GetScalars() is not None and pd.GetScalars().GetName() == "damage",
          f"{label}: active scalars are not 'damage'")
    check(pd.GetTensors() is not None and pd.GetTensors().GetName() == "stress",
          f"{label}: active tensors are not 'stress'")
    if time is not None:
        tv = grid.GetFieldData().GetArray("TimeValue")
        check(tv is not None and tv.GetValue(0) == time, f"{label}: TimeValue")
    return True


def check_pvd(path, prefix, times):
    label = f"pvd {os.path.basename(path)}"
    root = ET.parse(path).getroot()
    check(root.get("type") == "Collection", f"{label}: type {root.get('type')}")
    sets = root.findall("Collection/DataSet")
    got = [(float(d.get("timestep")), d.get("file")) for d in sets]
    want = [(t, f"{prefix}_{i:05d}.vtu") for i, t in enumerate(times)]
    check(got == want, f"{label}: lists {got}, want {want}")
    return [f for _, f in got]


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    with open(os.path.join(d, "expected.json")) as f:
        spec = json.load(f)
    dx = spec["dx"]
    x0 = paper_disc(dx)
    n = len(x0)
    check(n == 10112, f"the rebuilt paper disc has {n} particles, want 10,112")
    check(n == spec["n"], f"the test wrote {spec['n']} particles, the lattice here has {n}")

    files = [(spec["single"], 0, None)]
    listed = check_pvd(os.path.join(d, spec["prefix"] + ".pvd"), spec["prefix"], spec["times"])
    files += [(f, i, t) for i, (f, t) in enumerate(zip(listed, spec["times"]))]

    vtk_used = False
    for name, snapshot, time in files:
        path = os.path.join(d, name)
        if not check(os.path.exists(path), f"{name} (listed) does not exist"):
            continue
        x, fields = expected_fields(x0, dx, snapshot)
        check_with_meshio(path, x, fields, time)
        check_raw_xml(path, n)
        vtk_used = check_with_vtk(path, x, fields, time) or vtk_used

    readers = ["meshio " + meshio.__version__, "xml.etree+base64"]
    if vtk_used:
        import vtkmodules

        readers.append("vtk " + vtkmodules.__version__)
    else:
        readers.append("vtk: not installed, skipped")
    print(f"check_vtk.py: {len(files)} files, {n} points each; readers: {', '.join(readers)}")
    if failures:
        for m in failures:
            print("FAIL: " + m, file=sys.stderr)
        return 1
    print("check_vtk.py: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
