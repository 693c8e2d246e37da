"""Render one snapshot of a job to a PNG with the VTK library, off-screen (no ParaView needed):

    python docs/render_snapshot.py jobs/job1 docs/ucs_cracked.png [--step N] [--field NAME]

The particles are drawn as spheres of their radius, coloured by a point field of the
``dembatch vtk`` files (default ``broken bonds``: how many of the particle's bonds have broken —
the cracks; ``broken fraction``: the fraction of its bonds broken; e.g. ``displacement`` colours
by its magnitude); the last snapshot unless --step.
Needs ``pip install vtk`` (the test extra). Two views side by side: the front (x-y) and the
side (z-y).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import vtkmodules.vtkRenderingOpenGL2  # noqa: E402,F401  (the OpenGL back end)
from vtkmodules.util.numpy_support import numpy_to_vtk  # noqa: E402
from vtkmodules.vtkCommonCore import vtkPoints  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkPolyData  # noqa: E402
from vtkmodules.vtkFiltersSources import vtkSphereSource  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGWriter  # noqa: E402
from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor  # noqa: E402
from vtkmodules.vtkRenderingCore import (  # noqa: E402
    vtkActor,
    vtkColorTransferFunction,
    vtkGlyph3DMapper,
    vtkRenderer,
    vtkRenderWindow,
    vtkWindowToImageFilter,
)

from dembatch.vtk import job_frame  # noqa: E402
from engine.snapshots import SnapshotReader  # noqa: E402


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("job", type=Path)
    ap.add_argument("png", type=Path)
    ap.add_argument("--step", type=int, default=None)
    ap.add_argument("--field", default="broken bonds")
    ap.add_argument("--size", type=int, nargs=2, default=(1200, 800))
    a = ap.parse_args(argv)
    r = SnapshotReader(a.job / "snapshots.h5")
    step = int(r.steps[-1]) if a.step is None else a.step
    snap = r.snapshot(step)
    pos, pd, *_ = job_frame(snap, r.bond_groups, r.rotational)
    if a.field == "broken fraction":        # of the particle's bonds, broken by then
        total = np.zeros(pos.shape[0])
        for col in ("bond_id1", "bond_id2"):
            np.add.at(total, np.searchsorted(snap["id"], snap[col]), 1.0)
        pd[a.field] = pd["broken bonds"] / np.maximum(total, 1.0)
    values = np.asarray(pd[a.field], np.float64)
    if values.ndim == 2:
        values = np.linalg.norm(values, axis=1)
    poly = vtkPolyData()
    pts = vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(pos), deep=True))
    poly.SetPoints(pts)
    rad = numpy_to_vtk(np.ascontiguousarray(2.0 * pd["radius"]), deep=True)   # diameters
    rad.SetName("diameter")
    poly.GetPointData().AddArray(rad)
    val = numpy_to_vtk(values, deep=True)
    val.SetName(a.field)
    poly.GetPointData().AddArray(val)
    sphere = vtkSphereSource()
    sphere.SetThetaResolution(20)
    sphere.SetPhiResolution(20)
    lo, hi = float(values.min()), float(max(values.max(), values.min() + 1e-12))
    ctf = vtkColorTransferFunction()
    ctf.AddRGBPoint(lo, 0.80, 0.80, 0.78)
    ctf.AddRGBPoint(lo + 0.25 * (hi - lo), 0.95, 0.70, 0.25)
    ctf.AddRGBPoint(hi, 0.70, 0.05, 0.05)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(*a.size)
    centre = 0.5 * (pos.min(axis=0) + pos.max(axis=0))
    extent = float((pos.max(axis=0) - pos.min(axis=0)).max())
    for k, (eye, viewport) in enumerate((((0, 0, 1), (0.0, 0.0, 0.5, 1.0)),
                                         ((1, 0, 0), (0.5, 0.0, 1.0, 1.0)))):
        mapper = vtkGlyph3DMapper()
        mapper.SetInputData(poly)
        mapper.SetSourceConnection(sphere.GetOutputPort())
        mapper.SetScaleArray("diameter")
        mapper.SetScaleModeToScaleByMagnitude()
        mapper.SetScalarModeToUsePointFieldData()
        mapper.SelectColorArray(a.field)
        mapper.SetLookupTable(ctf)
        mapper.SetScalarRange(lo, hi)
        actor = vtkActor()
        actor.SetMapper(mapper)
        ren = vtkRenderer()
        ren.SetViewport(*viewport)
        ren.SetBackground(1.0, 1.0, 1.0)
        ren.AddActor(actor)
        if k == 1:
            bar = vtkScalarBarActor()
            bar.SetLookupTable(ctf)
            bar.SetTitle(a.field)
            bar.SetNumberOfLabels(4)
            bar.GetTitleTextProperty().SetColor(0, 0, 0)
            bar.GetLabelTextProperty().SetColor(0, 0, 0)
            bar.SetWidth(0.12)
            bar.SetHeight(0.5)
            ren.AddViewProp(bar)
        cam = ren.GetActiveCamera()
        cam.SetFocalPoint(*centre)
        cam.SetPosition(*(centre + 3.0 * extent * np.asarray(eye, float)))
        cam.SetViewUp(0, 1, 0)
        ren.ResetCamera()
        win.AddRenderer(ren)
    win.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.Update()
    w = vtkPNGWriter()
    w.SetFileName(str(a.png))
    w.SetInputConnection(grab.GetOutputPort())
    w.Write()
    print(f"{a.png}: step {step} of {a.job}, coloured by {a.field} ({lo:g} .. {hi:g})")


if __name__ == "__main__":
    main()
