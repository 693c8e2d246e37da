"""Generate the small GenGeo reference files used by tests/test_geo_file.py.

Run with Debian's python3-gengeo (GenGeo 1.4):  /usr/bin/python3 make_gengeo_files.py
Outputs: gengeo_block_2d.geo, gengeo_block_3d.geo (bonded random packings, "LSMGeometry 1.2").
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
    Vector3,
)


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


if __name__ == "__main__":
    block_2d("gengeo_block_2d.geo")
    block_3d("gengeo_block_3d.geo")
