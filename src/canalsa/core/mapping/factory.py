"""Mappings by name: :func:`mapping_from_name` and :data:`MAPPING_NAMES`."""

from __future__ import annotations

from ...typed_config import config_from_mapping
from ...errors import ConfigError
from ...vocabulary import MAPPING_NAMES
from .dynamic import DynamicMapping, DynamicMappingConfig
from .fixed import FixedAxesMapping
from .geosacs_axes import GeoSACSAxesMapping
from .mapped_axes import InputMapping
from .view_aligned import ViewAlignedMapping

__all__ = ["MAPPING_NAMES", "mapping_from_name"]




def mapping_from_name(name: str, **config: object) -> InputMapping:
    """Build a mapping from its name, as the CLI and configuration files give it.

    Parameters
    ----------
    name : {"fixed", "geosacs-axes", "dynamic", "view-aligned"}
        Case-insensitive; underscores are accepted for hyphens.
    **config
        Settings of :class:`DynamicMappingConfig` for "dynamic" (lists are accepted for the
        bands, as TOML gives them); the other mappings take none.

    Raises
    ------
    ConfigError
        For an unknown name, unknown or ill-typed settings, or settings given to a mapping
        that takes none.
    """
    key = name.strip().lower().replace("_", "-") if isinstance(name, str) else None
    where = f"mapping {name!r}"
    if key == "dynamic":
        return DynamicMapping(config_from_mapping(DynamicMappingConfig, config, where))
    if key not in MAPPING_NAMES:
        raise ConfigError(f"unknown input mapping {name!r}", fix=f"Use one of {', '.join(MAPPING_NAMES)}")
    if config:
        raise ConfigError(
            f"settings {sorted(config)} given to a mapping that takes none",
            where,
            "Only the 'dynamic' mapping has settings",
        )
    simple = {"fixed": FixedAxesMapping, "geosacs-axes": GeoSACSAxesMapping, "view-aligned": ViewAlignedMapping}
    return simple[key]()
