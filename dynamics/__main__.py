"""``python -m dynamics``: see :mod:`dynamics.cli`."""
import sys

try:
    from .cli import main
except KeyboardInterrupt:           # Ctrl-C while the modules load: the same one line as later
    print("dynamics: interrupted; nothing written", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
