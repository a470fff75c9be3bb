"""The data-driven reflectance model (Matusik et al. 2003), as `brdfkit db`.

- ``brdfkit.db.build(source, out=None, mapping="nielsen", components=45, embed=None, exclude=())``
  builds a model from a folder of MERL tables or a .jsonl of materials (``brdfkit db build``);
- ``brdfkit.db.load(path)`` reads a model file;
- ``model.info()`` (``db info --json``), ``model.project(table, components=None, embedded=False)``
  (``db project``), ``model.reconstruct(coords, embedded=False)`` (``db reconstruct --coords``),
  ``model.errors(table)`` (``db error --json``), ``model.directions(n, ...)`` (``db directions``),
  ``model.compare(dims=[5, 10, 15], random=100, seed=0)`` (``db compare --json``),
  ``model.map(out, embedded=False, ...)`` (``db map``);
- perceptual traits: ``model.traits(labels, components=5, c=1.0, custom_traits=False, out=None)``
  (``db traits``) gives a ``Traits``, ``Traits.load(path, model)`` reads TRAITS.json,
  ``model.classify(table, traits)`` (``db classify``) and
  ``model.navigate(traits, trait_name, amount, table=None, material=None, steps=1, manifold=False)``
  (``db navigate``).
"""

from ._brdfkit import Model, Traits
from ._brdfkit import build
from ._types import Directions, NavigationStep

load = Model.load

__all__ = ["Directions", "Model", "NavigationStep", "Traits", "build", "load"]
