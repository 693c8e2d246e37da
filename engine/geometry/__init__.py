"""Geometry: packings (random insertion, ESyS's seed-lattice + fitted-insertion packers of boxes
and spheres, grains, the GougeConfig layout, cubic/hexagonal/simple lattices), bonds between
touching particles (ESyS ConnectionFinder) and GenGeo/ESyS .geo files."""

from .blocks import cubic_block, hexag_block, rotate, simple_block, translate
from .connections import find_connections
from .fit_packer import PackingSpace, grid_points, grid_sphere_bbox, pack_grains
from .geo_file import read_geo, write_geo
from .gouge import gouge_layout
from .random_packer import packing_porosity, random_box_pack

__all__ = ["random_box_pack", "packing_porosity", "cubic_block", "hexag_block", "simple_block",
           "rotate", "translate", "find_connections", "read_geo", "write_geo", "PackingSpace",
           "grid_points", "grid_sphere_bbox", "pack_grains", "gouge_layout"]
