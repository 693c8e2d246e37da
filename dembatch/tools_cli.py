"""``dembatch grainextract`` and ``dembatch fracextract``: ESyS-Particle 2.3.5's post-processing
tools with their flags and output formats (engine/compat/esys_tools.py), on CheckPointer
files written by ESyS-Particle or by ``dembatch esys``. Every output is written through a
temporary file and a rename once all input has been read; bad input is a one-line error with
exit status 2."""
from __future__ import annotations

import sys

import click

__all__ = ["fracextract_cmd", "grainextract_cmd"]

_ESYS_ONLY_GRAIN = ("-fvtk", "-diff", "-rmass", "-rmf", "-rmft", "-minmass",
                    "-fv", "-profile", "-mprofile", "-grid", "-matrix", "-crossxy", "-crossxz",
                    "-crossyz", "-ppm", "-abrasion", "-rotlist", "-geo")
_ESYS_ONLY_FRAC = ("-pl",)
_CTX = {"ignore_unknown_options": True, "allow_extra_args": True,
        "help_option_names": ["-h", "--help"]}


def _fail(msg: str):
    click.echo(f"error: {msg}", err=True)
    sys.exit(2)


def _extra(ctx, tool: str, known_esys: tuple[str, ...]) -> None:
    if not ctx.args:
        return
    a = ctx.args[0]
    if a in known_esys:
        _fail(f"{tool}: ESyS's option {a} is not implemented by dembatch (see "
              f"'dembatch {tool} --help' for the options it has)")
    _fail(f"{tool}: unknown option or argument {a!r} (see 'dembatch {tool} --help')")


def _write_all(outputs: list[tuple[str, str]]) -> None:
    from engine.compat.esys_tools import write_atomic
    for path, text in outputs:
        try:
            write_atomic(path, text)
        except OSError as exc:
            _fail(f"{path}: cannot write ({exc.strerror})")


@click.command("grainextract", context_settings=_CTX)
@click.option("-i", "infile", required=True, metavar="FILE",
              help="Snapshot header <prefix>_t=<step>_0.txt.")
@click.option("-oc", "oc", metavar="FILE", help="Particles per grain: 'grain count' lines.")
@click.option("-om", "om", metavar="FILE", help="Mass per grain: 'grain mass' lines.")
@click.option("-list", "idlist", metavar="FILE",
              help="'particle_id grain(1-based) grain_mass' per particle, ids ascending.")
@click.option("-ocp", "ocp", metavar="FILE", help="'grain x y z': mass centre per grain.")
@click.option("-dm", "dm", nargs=3, type=(str, float, int), default=None,
              metavar="FILE BASE CUM", help="Grain-mass distribution (FILE.p), log bins of "
              "ratio BASE; CUM 0 density, 1 cumulative.")
@click.option("-dd", "dd", nargs=3, type=(str, float, int), default=None,
              metavar="FILE BASE CUM", help="Grain-'diameter' (cbrt of mass) distribution.")
@click.option("-dc", "dc", metavar="FILE", help="Particle-count distribution (FILE.p), "
              "bins of ratio 2.5.")
@click.option("-ds", "ds", nargs=2, type=(str, float), default=None, metavar="FILE BASE",
              help="Sieve distribution: grains and mass passing each diameter (FILE.p).")
@click.option("-p", "perc", type=float, default=None, metavar="PERC",
              help="Print the sieve diameter at the PERC-th mass percentile.")
@click.option("-vtk", "vtk", nargs=2, type=(str, float), default=None, metavar="BASE MINMASS",
              help="Each grain of mass > MINMASS as BASE.<k>.xml (VTK XML, particles as "
                   "points with their radius).")
@click.option("-avtk", "avtk", metavar="FILE", default=None,
              help="All particles as one VTK XML file with radius and grainmass.")
@click.option("-tag", "mintag", type=int, default=None, metavar="MINTAG",
              help="Ignore particles with tag < MINTAG.")
@click.option("-tagrange", "tagrange", nargs=2, type=int, default=None,
              metavar="MINTAG MAXTAG", help="Only particles with MINTAG <= tag <= MAXTAG.")
@click.option("-btag", "btag", type=int, default=-1, metavar="TAG",
              help="Only bonds with tag TAG.")
@click.pass_context
def grainextract_cmd(ctx, infile, oc, om, idlist, ocp, dm, dd, dc, ds, perc, vtk, avtk, mintag,
                     tagrange, btag):
    """Fragments (grains: particles still bonded together) of one snapshot, as ESyS's
    grainextract. Grains are numbered from 0 in the order of their smallest particle id."""
    from engine.compat import esys_tools as T
    _extra(ctx, "grainextract", _ESYS_ONLY_GRAIN)
    lo, hi = -1, 2**31 - 1
    if mintag is not None:
        lo = mintag
    if tagrange is not None:
        lo, hi = tagrange
    for b in (dm, dd, ds):
        if b and not b[1] > 1.0:
            _fail(f"grainextract: the bin ratio BASE must be > 1, got {b[1]:g}")
    try:
        frame = T.read_frame(infile)
    except (OSError, ValueError) as exc:
        _fail(f"grainextract: {exc}")
    fr, pos = T.grainextract_fragments(frame, lo, hi, btag)
    out = []
    if oc:
        out.append((oc, T.counts_text(fr)))
    if om:
        out.append((om, T.masses_text(fr)))
    if fr.n == 0 and (dc or dm or dd or ds):
        _fail(f"grainextract: {infile}: no particles selected, no distribution")
    if dc:
        out.append((dc + ".p", T.count_dist_text(fr)))
    if dm:
        out.append((dm[0] + ".p", T.mass_dist_text(fr, dm[1], dm[2])))
    if dd:
        out.append((dd[0] + ".p", T.diam_dist_text(fr, dd[1], dd[2])))
    if ds:
        out.append((ds[0] + ".p", T.sieve_dist_text(fr, ds[1])))
    if idlist:
        out.append((idlist, T.list_text(fr)))
    if ocp:
        out.append((ocp, T.centres_text(fr, pos)))
    if vtk or avtk:
        rad = T.selected_radii(frame, lo, hi)
    if vtk:
        out += [(f"{vtk[0]}.{k}.xml", text)
                for k, text in enumerate(T.grains_vtu(fr, pos, rad, vtk[1]))]
    if avtk:
        out.append((avtk, T.all_grains_vtu(fr, pos, rad)))
    _write_all(out)
    click.echo(f"{fr.n} components found")
    if perc is not None:
        click.echo(f"Diameter at {perc:g} percentile mass : "
                   f"{T.g6(T.percentile_diameter(fr, perc))}")


@click.command("fracextract", context_settings=_CTX)
@click.option("-i", "prefix", required=True, metavar="PREFIX",
              help="Snapshot prefix: reads PREFIX_t=<step>_0.txt.")
@click.option("-o", "output", metavar="FILE", default=None,
              help="Output: text 'x y z size step nx ny nz id1 id2' per broken bond, or with "
                   "-vtk a .vtu.")
@click.option("-t", "times", nargs=3, type=int, required=True, metavar="FIRST N STEP",
              help="Snapshots FIRST, FIRST+STEP, ... (N of them, N >= 2).")
@click.option("-rot", "rot", is_flag=True, help="RotSphere snapshots.")
@click.option("-ip", "ip", is_flag=True,
              help="Cracks at the particles' initial positions (with -rot, as ESyS).")
@click.option("-vtk", "vtk", is_flag=True, help="Write a VTK XML unstructured grid (.vtu).")
@click.option("-tag", "tag", type=int, default=None, metavar="TAG",
              help="With -rot: only bonds of particles with tag TAG (ESyS: first group only; "
                   "without -rot ESyS ignores it).")
@click.option("-t0", "t0", type=int, default=None, metavar="STEP",
              help="Accepted and ignored, as by ESyS's fracextract.")
@click.option("-list", "listbase", metavar="BASE", default=None,
              help="Also BASE_t=<step>_0.txt per snapshot: 'id n' broken bonds per particle "
                   "so far.")
@click.option("-prof", "prof", nargs=4, type=(str, float, float, int), default=None,
              metavar="FILE YMIN YMAX NBIN",
              help="Instead of -o: 'y sum(size^2)' per y bin of the cracks.")
@click.option("-dist", "dist", nargs=4, type=(str, float, float, int), default=None,
              metavar="FILE DMIN DMAX NBIN",
              help="Instead of -o: distribution of the distances between the cracks of the "
                   "last snapshot ('bin_centre fraction').")
@click.pass_context
def fracextract_cmd(ctx, prefix, output, times, rot, ip, vtk, tag, t0, listbase, prof, dist):
    """Broken bonds (cracks) between consecutive snapshots, as ESyS's fracextract: position
    (the point dividing the centre line r1 : r2), size (r1 + r2) / 2, the step of the snapshot
    where the bond is first missing, the unit normal between the centres and the two ids."""
    from engine.compat import esys_tools as T
    _extra(ctx, "fracextract", _ESYS_ONLY_FRAC)
    first, n, step = times
    if n < 2:
        _fail(f"fracextract: -t {first} {n} {step}: N must be >= 2")
    if step < 1:
        _fail(f"fracextract: -t {first} {n} {step}: STEP must be >= 1")
    if prof is not None and (prof[3] < 1 or not prof[2] > prof[1]):
        _fail(f"fracextract: -prof needs YMAX > YMIN and NBIN >= 1, got {prof[1]:g} "
              f"{prof[2]:g} {prof[3]}")
    if dist is not None and (dist[3] < 1 or not dist[2] > dist[1]):
        _fail(f"fracextract: -dist needs DMAX > DMIN and NBIN >= 1, got {dist[1]:g} "
              f"{dist[2]:g} {dist[3]}")
    if output is None and prof is None and dist is None:
        _fail("fracextract: give -o OUTPUT (or -prof, -dist)")
    lists = []

    def on_frame(s, so_far):
        if listbase:
            lists.append((f"{listbase}_t={s}_0.txt", T.particle_list_text(so_far)))

    try:
        cracks = T.fracextract(prefix, first, n, step, rot=rot, ip=ip, tag=tag,
                               on_frame=on_frame)
    except (OSError, ValueError) as exc:
        _fail(f"fracextract: {exc}")
    if dist is not None:       # ESyS: -dist writes only the distribution
        last = T.select_step(cracks, first + (n - 1) * step)
        _write_all([(dist[0], T.distance_dist_text(last, dist[1], dist[2], dist[3]))])
        click.echo(f"{last.n} broken bonds in the last snapshot")
        return
    if prof is not None:
        out = [(prof[0], T.profile_text(cracks, prof[1], prof[2], prof[3]))]
    elif vtk:
        out = [(output, T.cracks_vtu(cracks))]
    else:
        out = [(output, T.cracks_text(cracks))]
    _write_all(lists + out)
    click.echo(f"{cracks.n} broken bonds in {n} snapshots")
