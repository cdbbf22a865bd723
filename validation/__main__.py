"""``python -m validation``: the full model beside the pipeline's prediction."""
import sys

try:
    # one BLAS thread (the full model's matrices are a few hundred rows: threads only contend),
    # set before numpy is first imported
    from clikit.threads import single_threaded_env
    single_threaded_env()
    from .cli import main
except KeyboardInterrupt:           # Ctrl-C while the modules load: the same one line as later
    print("validation: interrupted; nothing written", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
