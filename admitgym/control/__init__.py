"""The paper's mathematics, numpy only: parameters, the controller eq. (28) and its describing function."""

from admitgym.control.admittance import VARIANTS, AdmittanceController, BatchAdmittanceController
from admitgym.control.params import SYMBOLS, UNITS, LimiterParams
from admitgym.control.schedule import Schedule

__all__ = [
    "SYMBOLS",
    "UNITS",
    "VARIANTS",
    "AdmittanceController",
    "BatchAdmittanceController",
    "LimiterParams",
    "Schedule",
]
