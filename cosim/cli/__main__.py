"""`python -m entry_cosim.cli`: the same as the `entry-cosim` command."""

from .main import main

main()
