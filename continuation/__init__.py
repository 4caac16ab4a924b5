"""motility's model-agnostic engine: characteristic functions, roots, tracking, Hopf points,
certificates, DDE time stepping, sweeps and the command line."""
from continuation.characteristic import BoundCharacteristic, CharacteristicEquation, from_callables
from continuation.errors import CertificateDisagreement, NumericalFailure
from continuation.precision import DOUBLE, Precision
from continuation.records import Certificate, DerivationCheck, HopfPoint, MergerPoint, Root

__all__ = ["BoundCharacteristic", "CharacteristicEquation", "from_callables",
           "CertificateDisagreement", "NumericalFailure", "DOUBLE", "Precision",
           "Certificate", "DerivationCheck", "HopfPoint", "MergerPoint", "Root"]
