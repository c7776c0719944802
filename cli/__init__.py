"""The ``demisurv`` command line: the composition root of the local commands, the HTTP client
of a running service and the launchers of its processes (``cli -> services -> models``)."""
