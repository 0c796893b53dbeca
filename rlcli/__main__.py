"""``python -m rlcli``: the same command line as the ``rlcli`` script."""

from .cli import main

main()
