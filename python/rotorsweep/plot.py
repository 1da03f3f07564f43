"""`python -m rotorsweep.plot DIR -o FILE`: a figure of an output folder (rotorsweep.plot)."""

import sys

from ._figures import main

if __name__ == "__main__":
    sys.exit(main())
