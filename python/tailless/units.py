"""What you think in, to the SI every tailless call takes: `1000 * units.FT` is 304.8 m.

Lengths to m, speeds to m/s, masses to kg, charges to A·h, temperatures to K."""

#: Lengths, m.
FT = 0.3048
IN = 0.0254
MM = 0.001
#: Speeds, m/s.
FT_S = 0.3048
KT = 1852.0 / 3600.0
KMH = 1.0 / 3.6
MPH = 0.44704
#: Masses, kg.
LB = 0.45359237
OZ = 0.028349523125
G = 0.001
#: Charge, A·h.
MAH = 0.001
#: Forces, N.
LBF = 4.4482216152605
KGF = 9.80665
GF = 0.00980665


def celsius(c: float) -> float:
    """°C to K."""
    return c + 273.15


def fahrenheit(f: float) -> float:
    """°F to K."""
    return (f - 32.0) * 5.0 / 9.0 + 273.15
