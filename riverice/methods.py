"""Import every built-in method module so that the registries are filled.

Each family package imports its own method modules in its ``__init__``; this
module imports the families. Add a new family here.
"""

import riverice.boundaries  # noqa: F401
import riverice.hydro  # noqa: F401
import riverice.integrators  # noqa: F401
import riverice.kernels  # noqa: F401
import riverice.laws  # noqa: F401
import riverice.neighbours  # noqa: F401
