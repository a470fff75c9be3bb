"""The data-driven reflectance model (Matusik et al. 2003), as `brdfkit db`.

- ``brdfkit.db.build(source, out=None, mapping="nielsen", components=45, embed=None, exclude=())``
  builds a model from a folder of MERL tables or a .jsonl of materials (``brdfkit db build``);
- ``brdfkit.db.load(path)`` reads a model file;
- ``model.info()`` (``db info --json``), ``model.project(table, components=None, embedded=False)``
  (``db project``), ``model.reconstruct(coords, embedded=False)`` (``db reconstruct --coords``).
"""

from ._brdfkit import Model
from ._brdfkit import build

load = Model.load

__all__ = ["Model", "build", "load"]
