"""Generate the small GenGeo reference files used by tests/test_geo_file.py.

GenGeo seeds its random generator itself, so re-running gives different (equally valid)
block packings; the format files are deterministic.

Run with Debian's python3-gengeo (GenGeo 1.4):  /usr/bin/python3 make_gengeo_files.py
Outputs: gengeo_block_2d.geo, gengeo_block_3d.geo (bonded random packings, "LSMGeometry 1.2")
and gengeo_format_2d.geo, gengeo_format_3d.geo (4 hand-placed spheres + bonds, to pin down the
number formatting, bond ordering and the 2D bounding-box line).
"""

from gengeo import (
    BoxWithLines2D,
    BoxWithPlanes3D,
    InsertGenerator2D,
    InsertGenerator3D,
    Line2D,
    MNTable2D,
    MNTable3D,
    Plane,
    Sphere,
    Vector3,
)

# (x, y, z, r) of the format-probe spheres; ids 10..13
FORMAT_SPHERES = [
    (1e-5, -0.5, 1.0 / 3, 0.5),
    (1.0, 1.0, 1.0, 0.25),
    (2.0, 1.0, 1.0, 1.0 / 7),
    (5.123456789012, 6.0, 7.0, 0.5),
]


def block_2d(name):
    lo = Vector3(0.0, 0.0, 0.0)
    hi = Vector3(6.0, 4.0, 0.0)
    box = BoxWithLines2D(minPoint=lo, maxPoint=hi)
    box.addLine(Line2D(startPoint=Vector3(6.0, 0.0, 0.0), endPoint=lo))
    box.addLine(Line2D(startPoint=hi, endPoint=Vector3(0.0, 4.0, 0.0)))
    box.addLine(Line2D(startPoint=Vector3(6.0, 0.0, 0.0), endPoint=hi))
    box.addLine(Line2D(startPoint=lo, endPoint=Vector3(0.0, 4.0, 0.0)))
    mntable = MNTable2D(minPoint=lo, maxPoint=hi, gridSize=2.5)
    packer = InsertGenerator2D(
        minRadius=0.15, maxRadius=0.4, insertFails=1000, maxIterations=1000, tolerance=1.0e-5
    )
    packer.generatePacking(volume=box, ntable=mntable, tag=0)
    mntable.generateBonds(tolerance=1.0e-5, bondID=0)
    mntable.write(name, 1)


def block_3d(name):
    lo = Vector3(0.0, 0.0, 0.0)
    hi = Vector3(3.0, 3.0, 3.0)
    box = BoxWithPlanes3D(minPoint=lo, maxPoint=hi)
    box.addPlane(Plane(origin=lo, normal=Vector3(1.0, 0.0, 0.0)))
    box.addPlane(Plane(origin=lo, normal=Vector3(0.0, 1.0, 0.0)))
    box.addPlane(Plane(origin=lo, normal=Vector3(0.0, 0.0, 1.0)))
    box.addPlane(Plane(origin=hi, normal=Vector3(-1.0, 0.0, 0.0)))
    box.addPlane(Plane(origin=hi, normal=Vector3(0.0, -1.0, 0.0)))
    box.addPlane(Plane(origin=hi, normal=Vector3(0.0, 0.0, -1.0)))
    mntable = MNTable3D(minPoint=lo, maxPoint=hi, gridSize=2.5, numGroups=1)
    packer = InsertGenerator3D(
        minRadius=0.2, maxRadius=0.5, insertFails=1000, maxIterations=1000, tolerance=1.0e-5
    )
    packer.generatePacking(volume=box, ntable=mntable, groupID=0, tag=1)
    mntable.generateBonds(groupID=0, tolerance=1.0e-5, bondID=7)
    mntable.write(name, 1)


def format_3d(name):
    t = MNTable3D(minPoint=Vector3(-2, -2, -2), maxPoint=Vector3(8, 8, 8.5), gridSize=2.5,
                  numGroups=1)
    for k, (x, y, z, r) in enumerate(FORMAT_SPHERES):
        s = Sphere(Vector3(x, y, z), r)
        s.setId(10 + k)
        s.setTag(k - 1)
        t.insert(s, 0)
    t.insertBond(12, 11, 3)  # GenGeo stores it as 11 12
    t.insertBond(10, 13, -1)
    t.write(name, 1)


def format_2d(name):
    t = MNTable2D(minPoint=Vector3(-2, -2, 0), maxPoint=Vector3(8, 8, 0), gridSize=2.5)
    for k, (x, y, _z, r) in enumerate(FORMAT_SPHERES):
        s = Sphere(Vector3(x, y, 0.0), r)
        s.setId(10 + k)
        s.setTag(k)
        t.insert(s, 0)
    t.insertBond(12, 11, 3)
    t.write(name, 1)


if __name__ == "__main__":
    format_2d("gengeo_format_2d.geo")
    format_3d("gengeo_format_3d.geo")
    block_2d("gengeo_block_2d.geo")
    block_3d("gengeo_block_3d.geo")
