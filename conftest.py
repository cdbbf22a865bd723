# Keep pytest's doctest collection to the library modules: command-line entry points and the
# benchmark scripts run work when imported, so they are not collected.
collect_ignore_glob = ["*/__main__.py", "bench/*", ".venv/*", "build/*", "figures/*", "generated/*"]
