import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import MerlTable
from ._types import Directions, NavigationStep

TableLike = Union[MerlTable, str, "os.PathLike[str]"]

class Model:
    @staticmethod
    def load(path: Union[str, "os.PathLike[str]"]) -> "Model": ...
    @property
    def names(self) -> List[str]: ...
    @property
    def components(self) -> int: ...
    def info(self) -> Dict[str, Any]: ...
    def project(
        self, table: Union[MerlTable, str, "os.PathLike[str]"], components: Optional[int] = None, embedded: bool = False
    ) -> np.ndarray: ...
    def reconstruct(self, coords: Sequence[float], embedded: bool = False) -> MerlTable: ...
    def errors(self, table: TableLike) -> List[Dict[str, float]]: ...
    def directions(
        self, n: int, components: Optional[int] = None, lambda_: float = 0.01, candidates: int = 4000, seed: int = 0
    ) -> Directions: ...
    def compare(self, dims: Sequence[int] = (5, 10, 15), random: int = 100, seed: int = 0) -> Dict[str, Any]: ...
    def map(
        self,
        out: Union[str, "os.PathLike[str]"],
        embedded: bool = False,
        width: int = 1400,
        height: int = 1000,
        cell: int = 72,
        spp: int = 16,
    ) -> None: ...
    def traits(
        self,
        labels: Union[str, "os.PathLike[str]"],
        components: int = 5,
        c: float = 1.0,
        custom_traits: bool = False,
        out: Optional[Union[str, "os.PathLike[str]"]] = None,
    ) -> "Traits": ...
    def classify(self, table: TableLike, traits: "Traits") -> Dict[str, float]: ...
    def navigate(
        self,
        traits: "Traits",
        trait_name: str,
        amount: float,
        table: Optional[TableLike] = None,
        material: Optional[str] = None,
        steps: int = 1,
        manifold: bool = False,
    ) -> List[NavigationStep]: ...
    def save(self, path: Union[str, "os.PathLike[str]"]) -> None: ...

class Traits:
    @staticmethod
    def load(path: Union[str, "os.PathLike[str]"], model: Model) -> "Traits": ...
    @property
    def names(self) -> List[str]: ...
    @property
    def components(self) -> int: ...
    def info(self) -> List[Dict[str, Any]]: ...
    def save(self, path: Union[str, "os.PathLike[str]"]) -> None: ...

def load(path: Union[str, "os.PathLike[str]"]) -> Model: ...
def build(
    source: Union[str, "os.PathLike[str]"],
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    mapping: str = "nielsen",
    components: int = 45,
    embed: Optional[int] = None,
    exclude: Sequence[str] = (),
) -> Model: ...
