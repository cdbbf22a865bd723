"""``python -m derivation {derive,coefficients,all}`` (see derivation/cli.py)."""
import sys

from .cli import main

sys.exit(main())
