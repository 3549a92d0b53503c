"""The bit model a case asks for."""

from __future__ import annotations

from .bit_model import BitModel
from .case import BitConfig, PdcBitConfig, QuasiStaticBitConfig, RollerConeBitConfig
from .off_bottom_bit import OffBottomBit
from .pdc_bit import PdcBit
from .quasi_static_bit import QuasiStaticBit
from .roller_cone_bit import RollerConeBit

__all__ = ["make_bit"]


def make_bit(config: BitConfig, dt_s: float) -> BitModel:
    """Build the bit model a case asks for.

    Args:
        config: the case's bit section.
        dt_s: solver step (s).
    """
    if isinstance(config, PdcBitConfig):
        return PdcBit(config, dt_s)
    if isinstance(config, RollerConeBitConfig):
        return RollerConeBit(config)
    if isinstance(config, QuasiStaticBitConfig):
        return QuasiStaticBit(config)
    return OffBottomBit()
