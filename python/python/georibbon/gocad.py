"""GOCAD ASCII files (TSurf, PLine, VSet) as :class:`georibbon.Mesh` objects."""

from __future__ import annotations

import os
from typing import Iterable, List, Union

from . import _georibbon
from ._mesh import Mesh

#: A GOCAD object read from or written to a file: a :class:`georibbon.Mesh`.
Object = Mesh


def read(path: Union[str, os.PathLike]) -> List[Mesh]:
    """Every object of a GOCAD ASCII file (``.ts``, ``.pl``, ``.vs``, or several in one
    file), in file order, read by the command line's reader: vertices z-up (a
    ``ZPOSITIVE Depth`` file is converted), triangles or segments over all parts,
    properties by name."""
    return [Mesh._from_dict(d) for d in _georibbon.gocad_read(os.fspath(path))]


def write(path: Union[str, os.PathLike], objects: Union[Mesh, Iterable[Mesh]]) -> None:
    """Write objects as GOCAD ASCII with the command line's writer (complete property
    declarations, atomic: a failure leaves no file)."""
    if isinstance(objects, Mesh):
        objects = [objects]
    _georibbon.gocad_write(os.fspath(path), [m._to_dict() for m in objects])
