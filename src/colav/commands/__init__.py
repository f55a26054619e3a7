"""CLI sub-commands. Each module here defines ``add_parser(subparsers)``; ``colav.cli`` finds
them automatically (sorted by module name), so a new command is one new file."""
