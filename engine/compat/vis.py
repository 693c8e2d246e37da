"""ESyS's esys.lsm.vis (core, povray and vtk): Scene, Camera, Sphere and colours, rendered to
PNG (or PNM) image files.

The API is the one the tutorial's §2.2.3–2.2.4 uses (bingle_vis.py, POVsnaps.py)::

    scene = pkg.Scene()                     # pkg = povray or vtk
    s = pkg.Sphere(centre, radius); s.apply(pkg.Colors.Red); scene.add(s)
    cam = scene.getCamera(); cam.setLookAt(Vec3(0,0,0)); cam.setPosn(Vec3(0,0,20))
    cam.setZoom(0.1)
    scene.render(offScreen=True, interactive=False, fileName="snap_0000.png", size=[800,600])

Only the image file is written (as in ESyS, whose .pov scene is a deleted temporary file), and
only on rank 0 under MPI. Which renderer draws it:

- ``povray`` package: POV-Ray when ``povray`` is on PATH, as ESyS does: the scene is written in
  POV-Ray's scene language, the same text ESyS 2.3.5 writes (orthographic camera with a
  shadowless light at its position; ``up`` = 2.05/zoom, ``right`` = −2.05/zoom × width/height
  in world units), and ``povray +Q9 +A0.1 -D -P +H<h> +W<w> +I<scene> +F<N|P> +O<file> +GA``
  is run (ESyS's arguments). Without povray on PATH: matplotlib's Agg, drawing the spheres
  of the same orthographic view (painter's order, each disc shaded in rings by POV-Ray's
  default finish, ambient 0.1 + diffuse 0.6 × cos, the light at the camera; a Finish's ambient
  and diffuse are used, its reflection, specular and roughness are POV-Ray's only, and a
  Pigment's transmit is drawn opaque, with a one-line note).
- ``vtk`` package: VTK off-screen when the ``vtk`` Python package is importable (parallel
  projection, ESyS's 10×10 sphere sources, visible height 2/zoom), otherwise matplotlib's Agg
  with the same view. (ESyS's own vtk package calls VTK 5's API, SetInput, gone since VTK 6.)

A povray that fails raises a one-line RuntimeError with its last message line (ESyS carries on
without the image). The first image from each renderer prints one line on stderr saying which
drew it. ``offScreen=False`` and ``interactive=True`` (a window on screen) cannot be honoured by
a batch run: the image is written off-screen and a one-line note says so. The other shapes,
modifiers and extractors of ESyS's vis packages (Box, Cylinder, Cone, Arrow, Capsule, Plane,
Checker, the extractors, TriangulatedSurface, ...) raise a one-line ``UnsupportedEsysCall``
naming them and what is implemented.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import types

import numpy as np

from engine.compat import unsupported

# ------------------------------------------------------------------------------ image formats


class ImageFormat:
    """An image format by name (ESyS's PNG and PNM)."""

    def __init__(self, name):
        self.name = name

    def getName(self):
        return self.name

    def __str__(self):
        return self.name

    def __repr__(self):
        return f"ImageFormat({self.name!r})"


PNG = ImageFormat("PNG")
PNM = ImageFormat("PNM")
_FORMATS = {"PNG": PNG, "PNM": PNM}


def getFormatFromName(formatName, ext=None):
    """The ImageFormat of a name ("png", "PNM", case-insensitive)."""
    fmt = _FORMATS.get(str(formatName).upper())
    if fmt is None:
        raise ValueError(f"esys.lsm.vis: no image format for {ext or formatName!r}; valid image "
                         f"formats are {', '.join(_FORMATS)}")
    return fmt


def getFormatFromExtension(fileName):
    """The ImageFormat of a file name's extension (snap.png → PNG)."""
    ext = os.path.splitext(str(fileName))[1]
    if not ext:
        raise ValueError(f"esys.lsm.vis: image file name {fileName!r} has no extension; use "
                         f".png or .pnm")
    return getFormatFromName(ext.lstrip("."), ext)


def _format(fileName, imageFormat):
    if imageFormat is None:
        return getFormatFromExtension(fileName)
    if isinstance(imageFormat, ImageFormat):
        return getFormatFromName(imageFormat.getName())
    return getFormatFromName(imageFormat)


# ------------------------------------------------------------------------------ colours


def _num(v: float) -> str:
    """A number as ESyS writes it into a scene: Python's str (ints stay ints)."""
    return str(v)


def _vec(vs) -> str:
    return ",".join(_num(v) for v in vs)


class RgbColor:
    """A colour (red, green, blue), each 0..1, with an optional name; indexable as a 3-tuple.
    ``writeSdl(f)`` writes it in POV-Ray's scene language (``rgb <r,g,b>``)."""

    def __init__(self, red, green, blue, name=None):
        for what, v in (("red", red), ("green", green), ("blue", blue)):
            if not isinstance(v, (int, float)) or not 0.0 <= v <= 1.0:
                raise ValueError(f"RgbColor: {what} must be a number in [0, 1], got {v!r}")
        self.rgb = (red, green, blue)
        self.name = name

    def __len__(self):
        return 3

    def __getitem__(self, i):
        return self.rgb[i]

    def __iter__(self):
        return iter(self.rgb)

    def getRgb(self):
        return self.rgb

    def getName(self):
        return self.name

    def setName(self, name):
        self.name = name

    def __mul__(self, fraction):
        return RgbColor(*(c * fraction for c in self.rgb))

    def __repr__(self):
        return f"RgbColor{self.rgb!r}" + (f" ({self.name})" if self.name else "")

    def writeSdl(self, f):
        f.write(f"rgb <{_vec(self.rgb)}>")


#: ESyS's named colours (POV-Ray's colors.inc), values as ESyS 2.3.5 has them
_COLOR_TABLE = {
    'Aquamarine': (0.439216, 0.858824, 0.576471),
    'BakersChoc': (0.36, 0.2, 0.09),
    'Black': (0, 0, 0),
    'Blue': (0, 0, 1),
    'BlueViolet': (0.62352, 0.372549, 0.623529),
    'Brass': (0.71, 0.65, 0.26),
    'BrightGold': (0.85, 0.85, 0.1),
    'Bronze': (0.55, 0.47, 0.14),
    'Bronze2': (0.65, 0.49, 0.24),
    'Brown': (0.647059, 0.164706, 0.164706),
    'CadetBlue': (0.372549, 0.623529, 0.623529),
    'CoolCopper': (0.85, 0.53, 0.1),
    'Copper': (0.72, 0.45, 0.2),
    'Coral': (1.0, 0.498039, 0.0),
    'CornflowerBlue': (0.258824, 0.258824, 0.435294),
    'Cyan': (0, 1, 1),
    'DarkBrown': (0.36, 0.25, 0.2),
    'DarkGreen': (0.184314, 0.309804, 0.184314),
    'DarkOliveGreen': (0.309804, 0.309804, 0.184314),
    'DarkOrchid': (0.6, 0.196078, 0.8),
    'DarkPurple': (0.53, 0.12, 0.47),
    'DarkSlateBlue': (0.119608, 0.137255, 0.556863),
    'DarkSlateGray': (0.184314, 0.309804, 0.309804),
    'DarkSlateGrey': (0.184314, 0.309804, 0.309804),
    'DarkTan': (0.59, 0.41, 0.31),
    'DarkTurquoise': (0.439216, 0.576471, 0.858824),
    'DarkWood': (0.52, 0.37, 0.26),
    'DimGray': (0.329412, 0.329412, 0.329412),
    'DimGrey': (0.329412, 0.329412, 0.329412),
    'DkGreenCopper': (0.29, 0.46, 0.43),
    'DustyRose': (0.52, 0.39, 0.39),
    'Feldspar': (0.82, 0.57, 0.46),
    'Firebrick': (0.556863, 0.137255, 0.137255),
    'Flesh': (0.96, 0.8, 0.69),
    'ForestGreen': (0.137255, 0.556863, 0.137255),
    'Gold': (0.8, 0.498039, 0.196078),
    'Goldenrod': (0.858824, 0.858824, 0.439216),
    'Gray': (0.752941, 0.752941, 0.752941),
    'Gray05': (0.05, 0.05, 0.05),
    'Gray10': (0.1, 0.1, 0.1),
    'Gray15': (0.15, 0.15, 0.15),
    'Gray20': (0.2, 0.2, 0.2),
    'Gray25': (0.25, 0.25, 0.25),
    'Gray30': (0.3, 0.3, 0.3),
    'Gray35': (0.35, 0.35, 0.35),
    'Gray40': (0.4, 0.4, 0.4),
    'Gray45': (0.45, 0.45, 0.45),
    'Gray50': (0.5, 0.5, 0.5),
    'Gray55': (0.55, 0.55, 0.55),
    'Gray60': (0.6, 0.6, 0.6),
    'Gray65': (0.65, 0.65, 0.65),
    'Gray70': (0.7, 0.7, 0.7),
    'Gray75': (0.75, 0.75, 0.75),
    'Gray80': (0.8, 0.8, 0.8),
    'Gray85': (0.85, 0.85, 0.85),
    'Gray90': (0.9, 0.9, 0.9),
    'Gray95': (0.95, 0.95, 0.95),
    'Green': (0, 1, 0),
    'GreenCopper': (0.32, 0.49, 0.46),
    'GreenYellow': (0.576471, 0.858824, 0.439216),
    'Grey': (0.752941, 0.752941, 0.752941),
    'HuntersGreen': (0.13, 0.37, 0.31),
    'IndianRed': (0.309804, 0.184314, 0.184314),
    'Khaki': (0.623529, 0.623529, 0.372549),
    'LightBlue': (0.74902, 0.847059, 0.847059),
    'LightGray': (0.658824, 0.658824, 0.658824),
    'LightGrey': (0.658824, 0.658824, 0.658824),
    'LightPurple': (0.87, 0.58, 0.98),
    'LightSteelBlue': (0.560784, 0.560784, 0.737255),
    'LightWood': (0.91, 0.76, 0.65),
    'LimeGreen': (0.196078, 0.8, 0.196078),
    'Magenta': (1, 0, 1),
    'MandarinOrange': (0.89, 0.47, 0.2),
    'Maroon': (0.556863, 0.137255, 0.419608),
    'MedPurple': (0.73, 0.16, 0.96),
    'MediumAquamarine': (0.196078, 0.8, 0.6),
    'MediumBlue': (0.196078, 0.196078, 0.8),
    'MediumForestGreen': (0.419608, 0.556863, 0.137255),
    'MediumGoldenrod': (0.917647, 0.917647, 0.678431),
    'MediumOrchid': (0.576471, 0.439216, 0.858824),
    'MediumSeaGreen': (0.258824, 0.435294, 0.258824),
    'MediumSlateBlue': (0.498039, 0.0, 1.0),
    'MediumSpringGreen': (0.498039, 1.0, 0.0),
    'MediumTurquoise': (0.439216, 0.858824, 0.858824),
    'MediumVioletRed': (0.858824, 0.439216, 0.576471),
    'MediumWood': (0.65, 0.5, 0.39),
    'Mica': (0, 0, 0),
    'MidnightBlue': (0.184314, 0.184314, 0.309804),
    'Navy': (0.137255, 0.137255, 0.556863),
    'NavyBlue': (0.137255, 0.137255, 0.556863),
    'NeonBlue': (0.3, 0.3, 1.0),
    'NeonPink': (1.0, 0.43, 0.78),
    'NewMidnightBlue': (0.0, 0.0, 0.61),
    'NewTan': (0.92, 0.78, 0.62),
    'OldGold': (0.81, 0.71, 0.23),
    'Orange': (1, 0.5, 0.0),
    'OrangeRed': (1.0, 0.25, 0.0),
    'Orchid': (0.858824, 0.439216, 0.858824),
    'PaleGreen': (0.560784, 0.737255, 0.560784),
    'Pink': (0.737255, 0.560784, 0.560784),
    'Plum': (0.917647, 0.678431, 0.917647),
    'Quartz': (0.85, 0.85, 0.95),
    'Red': (1, 0, 0),
    'RichBlue': (0.35, 0.35, 0.67),
    'Salmon': (0.435294, 0.258824, 0.258824),
    'Scarlet': (0.55, 0.09, 0.09),
    'SeaGreen': (0.137255, 0.556863, 0.419608),
    'SemiSweetChoc': (0.42, 0.26, 0.15),
    'Sienna': (0.556863, 0.419608, 0.137255),
    'Silver': (0.9, 0.91, 0.98),
    'SkyBlue': (0.196078, 0.6, 0.8),
    'SlateBlue': (0.0, 0.498039, 1.0),
    'SpicyPink': (1.0, 0.11, 0.68),
    'SpringGreen': (0.0, 1.0, 0.498039),
    'SteelBlue': (0.137255, 0.419608, 0.556863),
    'SummerSky': (0.22, 0.69, 0.87),
    'Tan': (0.858824, 0.576471, 0.439216),
    'Thistle': (0.847059, 0.74902, 0.847059),
    'Turquoise': (0.678431, 0.917647, 0.917647),
    'VLightGray': (0.8, 0.8, 0.8),
    'VLightGrey': (0.8, 0.8, 0.8),
    'VeryDarkBrown': (0.35, 0.16, 0.14),
    'VeryLightPurple': (0.94, 0.81, 0.99),
    'Violet': (0.309804, 0.184314, 0.309804),
    'VioletRed': (0.8, 0.196078, 0.6),
    'Wheat': (0.847059, 0.847059, 0.74902),
    'White': (1, 1, 1),
    'Yellow': (1, 1, 0),
    'YellowGreen': (0.6, 0.8, 0.196078),
}


class Colors:
    """Named colours as class attributes (``Colors.Red``, ``Colors.Gray50``, ...)."""

    def __init__(self):
        raise TypeError("Colors is a namespace of colours (Colors.Red, ...), not for "
                        "instantiation")


for _n, _rgb in _COLOR_TABLE.items():
    setattr(Colors, _n, RgbColor(*_rgb, name=_n))
del _n, _rgb


def findColor(colorName):
    """The colour of a name (case-insensitive), or None."""
    key = str(colorName).upper()
    for n in _COLOR_TABLE:
        if n.upper() == key:
            return getattr(Colors, n)
    return None


# ------------------------------------------------------------------------------ modifiers


class Modifier:
    """Base of what ``apply`` takes besides colours."""


class Pigment(Modifier):
    """POV-Ray pigment: a colour, optionally transmitting (0..1)."""

    def __init__(self, pigment, transmit=0.0):
        if not isinstance(pigment, RgbColor):
            raise ValueError(f"Pigment: pigment must be an RgbColor (e.g. Colors.Red), got "
                             f"{pigment!r}")
        self.pigment = pigment
        self.transmit = float(transmit)

    def writeSdl(self, f):
        f.write("pigment {")
        self.pigment.writeSdl(f)
        if self.transmit > 0.0:
            f.write(f" image_map {{ transmit {_num(self.transmit)}}}")
        f.write("}")


class Finish(Modifier):
    """POV-Ray finish (ESyS's defaults); the fallback renderers use ambient and diffuse."""

    def __init__(self, ambient=0.2, diffuse=0.5, reflection=0.25, specular=0.4,
                 roughness=0.01):
        self.ambient = ambient
        self.diffuse = diffuse
        self.reflection = reflection
        self.specular = specular
        self.roughness = roughness

    def writeSdl(self, f):
        f.write(f"finish {{ ambient {_num(self.ambient)} diffuse {_num(self.diffuse)} "
                f"reflection {_num(self.reflection)} specular {_num(self.specular)} "
                f"roughness {_num(self.roughness)}}}")


class Modifiable:
    """Something ``apply`` can colour: one modifier of each kind, the latest last."""

    def __init__(self):
        self._mods: dict = {}

    def _one(self, modifier, pkg):
        if modifier is None:
            return
        if isinstance(modifier, RgbColor):
            modifier = Pigment(modifier) if pkg == "povray" else modifier
        elif not isinstance(modifier, (Pigment, Finish)):
            raise unsupported(f"esys.lsm.vis {type(modifier).__name__} modifier",
                              "apply() takes colours (Colors.Red, RgbColor(r, g, b)), Pigment "
                              "and Finish")
        self._mods.pop(type(modifier), None)
        self._mods[type(modifier)] = modifier

    def apply(self, modifiers):
        if modifiers is not None and hasattr(modifiers, "__iter__") and \
                not isinstance(modifiers, RgbColor):
            for m in modifiers:
                self._one(m, self._pkg)
        else:
            self._one(modifiers, self._pkg)

    applySingle = apply

    def getModifierList(self):
        return list(self._mods.values())

    def _colour(self):
        for m in self._mods.values():
            if isinstance(m, Pigment):
                return tuple(float(c) for c in m.pigment)
            if isinstance(m, RgbColor):
                return tuple(float(c) for c in m)
        return (1.0, 1.0, 1.0)

    def _finish(self):
        fin = self._mods.get(Finish)
        if fin is None:
            return (0.1, 0.6)          # POV-Ray's default finish
        return (float(fin.ambient), float(fin.diffuse))


class Sphere(Modifiable):
    """A sphere (centre, radius) of a scene."""

    _pkg = "povray"

    def __init__(self, center, radius):
        super().__init__()
        c = tuple(center)
        if len(c) != 3:
            raise ValueError(f"Sphere: center must have 3 components, got {center!r}")
        if not radius > 0:
            raise ValueError(f"Sphere: radius must be > 0, got {radius!r}")
        self.center = center
        self.radius = radius

    def getCenter(self):
        return self.center

    def getRadius(self):
        return self.radius

    def writeSdl(self, f):
        f.write(f"sphere {{<0,0,0> {_num(self.radius)}\n")
        for m in self.getModifierList():
            m.writeSdl(f)
        f.write(f"\ntranslate <{_vec(self.center)}>}}")


# ------------------------------------------------------------------------------ povray scene


class Background:
    def __init__(self, color):
        self.color = color

    def writeSdl(self, f):
        f.write("background {")
        self.color.writeSdl(f)
        f.write("}")


class LightSource:
    """POV-Ray light source (ESyS's default: white, shadowless)."""

    def __init__(self, posn, color=None, type="shadowless"):
        self.posn = posn
        self.color = Colors.White if color is None else color
        self.type = type

    def getPosn(self):
        return self.posn

    def setPosn(self, posn):
        self.posn = posn

    def getColor(self):
        return self.color

    def setColor(self, color):
        self.color = color

    def writeSdl(self, f):
        f.write(f"light_source {{\n<{_vec(self.posn)}>\n")
        self.color.writeSdl(f)
        f.write(f"\n{self.type}\n}}")


class Camera:
    """POV-Ray's orthographic camera as ESyS sets it up: position, look-at point and zoom
    (the view is 2.05/zoom high and 2.05/zoom × width/height wide, in world units)."""

    def __init__(self, posn, lookAt, angle=70.0):
        self.posn = posn
        self.lookAt = lookAt
        self.angle = angle
        self.type = "orthographic"
        self.right = (-1.0, 0.0, 0.0)       # POV-Ray is left-handed: right-handed view
        self.up = (0.0, 1.0, 0.0)
        self.direction = (0.0, 0.0, 0.1)
        self.zoomFactor = 1.0

    def getPosn(self):
        return self.posn

    def setPosn(self, posn):
        self.posn = posn

    def getLookAt(self):
        return self.lookAt

    def setLookAt(self, lookAt):
        self.lookAt = lookAt

    def setDirection(self, dir):
        self.direction = dir

    def setZoom(self, factor):
        if not factor > 0:
            raise ValueError(f"Camera.setZoom: factor must be > 0, got {factor!r}")
        self.zoomFactor = factor

    def getZoom(self):
        return self.zoomFactor

    def rotatePosn(self, axis, axisPt):
        from engine.compat.vec import Vec3
        self.setPosn(Vec3(self.getPosn()).rotate(Vec3(axis), Vec3(axisPt)))

    def rotate(self, axis, axisPt):
        from engine.compat.vec import Vec3
        self.setPosn(Vec3(self.getPosn()).rotate(Vec3(axis), Vec3(axisPt)))
        self.setLookAt(Vec3(self.getLookAt()).rotate(Vec3(axis), Vec3(axisPt)))

    def setAspect(self, size):
        self.right = (-abs(float(size[0]) / float(size[1])), 0.0, 0.0)
        self.up = (0.0, 1.0, 0.0)

    def getUp(self):
        return tuple(c * (2.05 / self.zoomFactor) for c in self.up)

    def getRight(self):
        return tuple(c * (2.05 / self.zoomFactor) for c in self.right)

    def writeSdl(self, f):
        f.write(f"camera {{\n{self.type}\nlocation <{_vec(self.posn)}>\n"
                f"direction <{_vec(self.direction)}>\nup <{_vec(self.getUp())}>\n"
                f"right <{_vec(self.getRight())}>\nlook_at <{_vec(self.lookAt)}>\n}}")

    def _view(self, size):
        """(position, look-at, visible width, visible height) in world units."""
        h = 2.05 / self.zoomFactor
        return self.posn, self.lookAt, h * abs(size[0] / size[1]), h


class LightedCamera(Camera):
    """The povray Scene's camera: a Camera with a light source that follows it."""

    def __init__(self, posn, lookAt, angle=70.0):
        super().__init__(posn, lookAt, angle)
        self.lightSource = LightSource(posn=self.getPosn())

    def setLightSource(self, lightSource):
        self.lightSource = lightSource
        self.lightSource.setPosn(self.getPosn())

    def setPosn(self, posn):
        super().setPosn(posn)
        self.lightSource.setPosn(posn)

    def writeSdl(self, f):
        super().writeSdl(f)
        self.lightSource.writeSdl(f)


class RenderDefaults:
    """Default offScreen, size and interactive of Scene.render (ESyS's: False, [256, 256],
    True)."""

    def __init__(self, defaultOffScreen=False, defaultSize=(256, 256), defaultInteractive=True):
        self.defaultOffScreen = defaultOffScreen
        self.defaultSize = list(defaultSize)
        self.defaultInteractive = defaultInteractive

    def get(self, offScreen=None, size=None, interactive=None):
        return (self.defaultOffScreen if offScreen is None else offScreen,
                self.defaultSize if size is None else size,
                self.defaultInteractive if interactive is None else interactive)


def _check_size(size):
    try:
        w, h = (int(s) for s in size)
    except (TypeError, ValueError):
        raise ValueError(f"Scene.render: size must be [width, height] in pixels, got "
                         f"{size!r}") from None
    if w <= 0 or h <= 0 or w != size[0] or h != size[1]:
        raise ValueError(f"Scene.render: size must be two positive integers [width, height], "
                         f"got {size!r}")
    return w, h


class _SceneBase:
    _pkg = "povray"

    def __init__(self, renderDefaults=None):
        self.renderDefaults = renderDefaults or RenderDefaults()
        self.objectList = []
        self.background = Colors.White

    def add(self, object):
        if not isinstance(object, Sphere):
            raise unsupported(f"esys.lsm.vis.{self._pkg}.Scene.add({type(object).__name__})",
                              "dembatch's scenes hold Spheres only")
        self.objectList.append(object)

    def clear(self):
        self.objectList = []

    def setBackground(self, color):
        if not isinstance(color, RgbColor):
            raise ValueError(f"Scene.setBackground: color must be an RgbColor (e.g. "
                             f"Colors.White), got {color!r}")
        self.background = color

    def getBackground(self):
        return self.background

    def getRenderDefaults(self, offScreen=None, interactive=None, size=None):
        return self.renderDefaults.get(offScreen, size, interactive)

    def render(self, offScreen=None, interactive=None, fileName=None, imageFormat=None,
               size=None):
        """Write the image of the scene to ``fileName`` (.png or .pnm)."""
        offScreen, size, interactive = self.renderDefaults.get(offScreen, size, interactive)
        w, h = _check_size(size)
        if fileName is None:
            raise ValueError(f"esys.lsm.vis.{self._pkg}.Scene.render: fileName is needed "
                             f"(dembatch renders to image files only: .png or .pnm)")
        fmt = _format(fileName, imageFormat)
        if not offScreen or (interactive and self._pkg == "vtk"):
            from engine.compat.lsm import _note
            _note(f"Scene.render(offScreen={offScreen}, interactive={interactive}): "
                  f"no window in a batch run; {fileName} is rendered off-screen")
        from engine.parallel.comm import world_rank
        if world_rank() != 0:
            return
        self._render(str(fileName), fmt, w, h)

    def _spheres(self):
        """(centre, radius, rgb, (ambient, diffuse)) of each sphere, for the fallbacks."""
        if any(isinstance(m, Pigment) and m.transmit > 0.0
               for o in self.objectList for m in o.getModifierList()):
            from engine.compat.lsm import _note
            _note("Pigment(transmit=...) is drawn opaque without POV-Ray")
        return [(np.asarray(tuple(s.getCenter()), dtype=float), float(s.getRadius()),
                 s._colour(), s._finish()) for s in self.objectList]


class Scene(_SceneBase):
    """esys.lsm.vis.povray.Scene: spheres, a LightedCamera at (0,0,-10) looking at the origin,
    a white background; ``render`` runs POV-Ray (or the fallback, see the module)."""

    def __init__(self, renderDefaults=None):
        super().__init__(renderDefaults)
        self.camera = LightedCamera(posn=[0, 0, -10], lookAt=[0, 0, 0])

    def getCamera(self):
        return self.camera

    def setCamera(self, camera):
        if not isinstance(camera, Camera):
            raise ValueError(f"Scene.setCamera: a povray Camera is needed, got {camera!r}")
        self.camera = camera

    def writeSdl(self, f, size=(256, 256)):
        """The scene in POV-Ray's scene language, as ESyS writes it for povray."""
        self.camera.setAspect(size)
        for o in (Background(self.background), self.camera, *self.objectList):
            o.writeSdl(f)
            f.write("\n\n")

    def getSdl(self, size=(256, 256)) -> str:
        import io
        buf = io.StringIO()
        self.writeSdl(buf, size)
        return buf.getvalue()

    def _render(self, fileName, fmt, w, h):
        exe = shutil.which("povray")
        if exe is None:
            _announce("matplotlib", "matplotlib Agg (povray is not on PATH)")
            _render_agg(fileName, fmt, w, h, self.background, self._spheres(),
                        self.camera._view((w, h)))
            return
        _announce("povray", f"POV-Ray ({exe})")
        fd, pov = tempfile.mkstemp(suffix=".pov")
        try:
            with os.fdopen(fd, "w") as f:
                self.writeSdl(f, (w, h))
            args = [exe, "+Q9", "+A0.1", "-D", "-P", f"+H{h}", f"+W{w}", f"+I{pov}",
                    "+FN" if fmt is PNG else "+FP", f"+O{fileName}", "+GA"]
            out = subprocess.run(args, stdin=subprocess.DEVNULL, capture_output=True,
                                 text=True)
        finally:
            os.unlink(pov)
        if out.returncode != 0 or not os.path.exists(fileName):
            err = [ln for ln in (out.stderr + out.stdout).splitlines() if ln.strip()]
            raise RuntimeError(f"povray failed to render {fileName} (exit {out.returncode}): "
                               f"{err[-1] if err else 'no output'}")


# ------------------------------------------------------------------------------ vtk scene


class VtkCamera:
    """esys.lsm.vis.vtk's camera: parallel projection, position (default (0,0,1)), focal point
    (look-at, default the origin); ``setZoom(f)`` zooms by f (cumulative, as VTK's Zoom): the
    visible height is 2/zoom world units."""

    def __init__(self):
        self.posn = (0.0, 0.0, 1.0)
        self.lookAt = (0.0, 0.0, 0.0)
        self.zoomFactor = 1.0
        self._scale = 1.0           # VTK's parallel scale: half the visible height
        self.angle = 70.0

    def getPosn(self):
        return self.posn

    def setPosn(self, posn):
        self.posn = tuple(float(c) for c in posn)

    def getLookAt(self):
        return self.lookAt

    def setLookAt(self, lookAt):
        self.lookAt = tuple(float(c) for c in lookAt)

    def setZoom(self, factor):
        if not factor > 0:
            raise ValueError(f"Camera.setZoom: factor must be > 0, got {factor!r}")
        self.zoomFactor = factor
        self._scale /= factor

    def getZoom(self):
        return self.zoomFactor

    def setAngle(self, angle):
        self.angle = angle

    def getAngle(self):
        return self.angle

    rotatePosn = Camera.rotatePosn
    rotate = Camera.rotate

    def __getattr__(self, attr):
        # ESyS's vtk Camera passes other calls to its vtkCamera (SetViewUp, Azimuth, ...)
        if attr[:1].isupper():
            raise unsupported(f"esys.lsm.vis.vtk Camera.{attr} (a vtkCamera method)",
                              "dembatch's vtk Camera has setPosn, setLookAt, setZoom, "
                              "setAngle, rotate and rotatePosn")
        raise AttributeError(f"vtk Camera has no attribute {attr!r}")

    def _view(self, size):
        h = 2.0 * self._scale
        return self.posn, self.lookAt, h * abs(size[0] / size[1]), h


class VtkSphere(Sphere):
    _pkg = "vtk"


class VtkScene(_SceneBase):
    """esys.lsm.vis.vtk.Scene: rendered by VTK off-screen when the vtk package is importable,
    else by matplotlib's Agg."""

    _pkg = "vtk"

    def __init__(self, renderDefaults=None):
        super().__init__(renderDefaults)
        self.camera = VtkCamera()

    def getCamera(self):
        return self.camera

    def _render(self, fileName, fmt, w, h):
        view = self.camera._view((w, h))
        try:
            import vtkmodules  # noqa: F401
        except ImportError:
            _announce("matplotlib", "matplotlib Agg (the vtk package is not importable)")
            _render_agg(fileName, fmt, w, h, self.background, self._spheres(), view)
            return
        _announce("vtk", "VTK off-screen")
        _render_vtk(fileName, fmt, w, h, self.background, self._spheres(), view)


# ------------------------------------------------------------------------------ renderers

_announced: set = set()


def _announce(key: str, what: str) -> None:
    if key not in _announced:
        _announced.add(key)
        print(f"esys.lsm.vis: images rendered with {what}", file=sys.stderr)


def _basis(posn, lookAt):
    """Unit view direction, screen right and screen up of a camera (sky +y, right-handed)."""
    p = np.asarray(tuple(posn), dtype=float)
    d = np.asarray(tuple(lookAt), dtype=float) - p
    n = np.linalg.norm(d)
    if not n > 0:
        raise ValueError("Camera: position and look-at point coincide; set them apart")
    d /= n
    sky = np.array([0.0, 1.0, 0.0])
    if abs(d @ sky) > 1 - 1e-12:            # looking along y: sky +z
        sky = np.array([0.0, 0.0, 1.0])
    r = np.cross(d, sky)
    r /= np.linalg.norm(r)
    return p, d, r, np.cross(r, d)


def _render_agg(fileName, fmt, w, h, background, spheres, view):
    """The spheres in orthographic projection, drawn with matplotlib's Agg in painter's order
    (far first), each disc in rings shaded ambient + diffuse × cos(normal, light at camera)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import EllipseCollection
    from matplotlib.figure import Figure
    posn, lookAt, vw, vh = view
    p, d, r, u = _basis(posn, lookAt)
    fig = Figure(figsize=(w / 100.0, h / 100.0), dpi=100)
    FigureCanvasAgg(fig)
    fig.patch.set_facecolor(tuple(float(c) for c in background))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    ax.set_xlim(-vw / 2, vw / 2)
    ax.set_ylim(-vh / 2, vh / 2)
    ax.set_aspect("auto")
    if spheres:
        rel = np.array([c for c, *_ in spheres]) - p
        rad = np.array([s[1] for s in spheres])
        rgb = np.array([s[2] for s in spheres], dtype=float)
        amb, dif = np.array([s[3] for s in spheres], dtype=float).T
        depth = rel @ d
        keep = np.nonzero(depth + rad > 0)[0]           # not behind the camera plane
        order = keep[np.argsort(-depth[keep], kind="stable")]
        rings = 12
        rho = 1.0 - np.arange(rings) / rings             # ring k covers rho_k .. rho_k - 1/rings
        cos = np.sqrt(np.clip(1.0 - (rho - 0.5 / rings) ** 2, 0.0, None))
        shade = amb[order, None] + dif[order, None] * cos[None, :]      # (spheres, rings)
        colours = np.clip(rgb[order, None, :] * shade[:, :, None], 0.0, 1.0).reshape(-1, 3)
        diam = (2.0 * rad[order, None] * rho[None, :]).ravel()
        xy = np.repeat(np.stack([rel[order] @ r, rel[order] @ u], axis=1), rings, axis=0)
        ax.add_collection(EllipseCollection(diam, diam, np.zeros_like(diam), units="xy",
                                            offsets=xy, offset_transform=ax.transData,
                                            facecolors=colours, edgecolors="none",
                                            antialiased=True))
    _write_canvas(fig, fileName, fmt)


def _write_canvas(fig, fileName, fmt):
    canvas = fig.canvas
    canvas.draw()
    rgb = np.asarray(canvas.buffer_rgba())[:, :, :3]
    _write_rgb(rgb, fileName, fmt)


def _write_rgb(rgb, fileName, fmt):
    """An RGB uint8 array (rows top first) as PNG or binary PNM, through a temp file."""
    tmp = f"{fileName}.tmp{os.getpid()}"
    if fmt is PNG:
        from PIL import Image  # Pillow: matplotlib's own image library
        Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8), "RGB").save(tmp, "PNG")
    else:
        with open(tmp, "wb") as f:
            f.write(f"P6\n{rgb.shape[1]} {rgb.shape[0]}\n255\n".encode())
            f.write(np.ascontiguousarray(rgb, dtype=np.uint8).tobytes())
    os.replace(tmp, fileName)


def _render_vtk(fileName, fmt, w, h, background, spheres, view):
    """VTK off-screen: the spheres as glyphs of one 10×10 sphere source (ESyS's resolution),
    scaled by radius and coloured per sphere, in parallel projection with the camera's
    position, focal point and parallel scale."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL back end)
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkPolyData
    from vtkmodules.vtkFiltersCore import vtkGlyph3D
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkRenderingCore import (
        vtkActor,
        vtkPolyDataMapper,
        vtkRenderer,
        vtkRenderWindow,
        vtkWindowToImageFilter,
    )
    posn, lookAt, vw, vh = view
    _, d, r, u = _basis(posn, lookAt)
    ren = vtkRenderer()
    ren.SetBackground(*(float(c) for c in background))
    if spheres:
        pts = vtkPoints()
        pts.SetData(numpy_to_vtk(np.array([c for c, *_ in spheres], dtype=float), deep=True))
        cloud = vtkPolyData()
        cloud.SetPoints(pts)
        radius = numpy_to_vtk(np.array([s[1] for s in spheres], dtype=float), deep=True)
        radius.SetName("radius")
        rgb = np.clip(np.round(np.array([s[2] for s in spheres], dtype=float) * 255), 0, 255)
        colour = numpy_to_vtk(rgb.astype(np.uint8), deep=True)
        colour.SetName("colour")
        cloud.GetPointData().AddArray(radius)
        cloud.GetPointData().AddArray(colour)
        cloud.GetPointData().SetActiveScalars("radius")
        src = vtkSphereSource()
        src.SetRadius(1.0)
        src.SetPhiResolution(10)
        src.SetThetaResolution(10)
        glyph = vtkGlyph3D()
        glyph.SetSourceConnection(src.GetOutputPort())
        glyph.SetInputData(cloud)
        glyph.SetScaleModeToScaleByScalar()
        glyph.SetScaleFactor(1.0)
        glyph.SetColorModeToColorByScalar()
        glyph.OrientOff()
        glyph.Update()
        out = glyph.GetOutput()
        mapper = vtkPolyDataMapper()
        mapper.SetInputData(out)
        mapper.SetScalarModeToUsePointFieldData()
        mapper.SelectColorArray("colour")
        mapper.SetColorModeToDirectScalars()
        mapper.ScalarVisibilityOn()
        actor = vtkActor()
        actor.SetMapper(mapper)
        ren.AddActor(actor)
    cam = ren.GetActiveCamera()
    cam.ParallelProjectionOn()
    cam.SetPosition(*(float(c) for c in posn))
    cam.SetFocalPoint(*(float(c) for c in lookAt))
    cam.SetViewUp(*u)
    cam.SetParallelScale(vh / 2.0)
    cam.SetClippingRange(1e-4, 1e8)
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(w, h)
    win.Render()
    grab = vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    img = grab.GetOutput()
    nx, ny, _ = img.GetDimensions()
    pix = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(ny, nx, -1)[::-1, :, :3]
    win.Finalize()
    _write_rgb(np.ascontiguousarray(pix, dtype=np.uint8), fileName, fmt)


# ------------------------------------------------------------------------------ the modules

#: public classes and functions of ESyS 2.3.5's vis packages that dembatch does not implement
#: (tests/data/esys_vis/vis_names.json has them all); using one raises UnsupportedEsysCall
_NOT_IMPLEMENTED = {
    "core": ("Arrow", "ArrowExtractor", "Box", "Camera", "Capsule", "CapsuleDisk", "Cone",
             "Cylinder", "CylinderExtractor", "Disk", "DiskExtractor", "EdgeData",
             "EdgeExtractor", "Extractor", "GlyphData", "PointExtractor", "Scene",
             "SphereExtractor", "SurfaceData", "TriangulatedSurface", "TruncatedCone",
             "raiseExceptionWhenNotImplemented", "raiseNotImplemented"),
    "povray": ("Arrow", "ArrowExtractor", "BoolOption", "BoolValOption", "Box", "Capsule",
               "CapsuleDisk", "Checker", "Cone", "Cube", "Cylinder", "CylinderExtractor", "Disk",
               "DiskExtractor", "DisplayPauseOption", "EdgeData", "EdgeExtractor", "Extractor",
               "GlyphData", "ListOption", "Option", "Orientation", "Pattern", "Plane",
               "PointExtractor", "PovProcess", "PovRenderer", "PovSdlInput", "Renderer", "Scale",
               "SingleOption", "SphereExtractor", "SurfaceData", "TriangulatedSurface",
               "TruncatedCone", "Union", "raiseNotImplemented", "writeVec"),
    "vtk": ("Arrow", "ArrowExtractor", "Box", "Cone", "Cube", "Cylinder", "CylinderExtractor",
            "Disk", "DiskExtractor", "EdgeData", "EdgeExtractor", "FieldMap", "GlyphData",
            "GlyphExtractor", "PointExtractor", "Renderer", "SphereExtractor", "SurfaceData",
            "TriangulatedSurface", "computeRotateWxyz", "getVtkDataArrayClass",
            "raiseNotImplemented"),
}
_COMMON = {"RgbColor": RgbColor, "Colors": Colors, "findColor": findColor,
           "RenderDefaults": RenderDefaults}
_CONTENTS = {
    "core": {**_COMMON, "Sphere": Sphere, "Modifiable": Modifiable, "Modifier": Modifier,
             "ImageFormat": ImageFormat, "PNG": PNG, "PNM": PNM,
             "getFormatFromName": getFormatFromName,
             "getFormatFromExtension": getFormatFromExtension},
    "povray": {**_COMMON, "Scene": Scene, "Camera": Camera, "LightedCamera": LightedCamera,
               "Sphere": Sphere, "Pigment": Pigment, "Finish": Finish,
               "Background": Background, "LightSource": LightSource,
               "Modifiable": Modifiable, "Modifier": Modifier},
    "vtk": {**_COMMON, "Scene": VtkScene, "Camera": VtkCamera, "Sphere": VtkSphere,
            "Modifiable": Modifiable, "Modifier": Modifier},
}


def _module_getattr(pkg: str):
    implemented = ", ".join(sorted(n for n in _CONTENTS[pkg] if n[0].isupper()))
    if pkg == "core":
        implemented += "; Scene and Camera are in esys.lsm.vis.povray and .vtk"

    def __getattr__(name):
        if name in _NOT_IMPLEMENTED[pkg]:
            raise unsupported(f"esys.lsm.vis.{pkg}.{name}",
                              f"dembatch's esys.lsm.vis.{pkg} has {implemented}")
        raise AttributeError(f"module 'esys.lsm.vis.{pkg}' has no attribute {name!r}")
    return __getattr__


def vis_modules() -> dict[str, types.ModuleType]:
    """New module objects esys.lsm.vis, esys.lsm.vis.core, .povray and .vtk."""
    vis = types.ModuleType("esys.lsm.vis", "Visualisation (dembatch: see engine/compat/vis.py).")
    vis.__path__ = []
    mods = {"esys.lsm.vis": vis}
    for pkg, contents in _CONTENTS.items():
        mod = types.ModuleType(f"esys.lsm.vis.{pkg}", __doc__)
        mod.__path__ = []
        mod.__dict__.update(contents)
        mod.__all__ = sorted(contents)
        mod.__getattr__ = _module_getattr(pkg)
        setattr(vis, pkg, mod)
        mods[f"esys.lsm.vis.{pkg}"] = mod
    return mods
