"""Geometry generators (particle packings)."""

from .random_packer import packing_porosity, random_box_pack

__all__ = ["random_box_pack", "packing_porosity"]
