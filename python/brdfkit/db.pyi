import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import MerlTable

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
