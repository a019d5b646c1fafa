"""aeroscale: aeroservoelastic analysis and aeroelastic scaling of typical wing sections."""

from aeroscale.markers import hookimpl

__version__ = "0.1.0"

__all__ = ["__version__", "hookimpl"]
