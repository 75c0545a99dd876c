"""``python -m dynaclimb.cli``: the ``dynaclimb`` command."""

from dynaclimb.cli import main

main()
