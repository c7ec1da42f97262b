"""Allow ``python -m spacearm_cli``."""

from spacearm_cli.cli import main

main()
