"""riverice: SPH simulation of river ice dynamics (Shen, Su & Liu 2000).

Units are SI throughout (m, s, kg, Pa).
"""

__version__ = "0.1.0"
