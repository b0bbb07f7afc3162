"""The ``islider`` command line.

    islider reproduce [--out DIR] [--quick]      the paper's Fig. 5, Fig. 6 and numbers
    islider simulate [options | --config F.toml] one design: metrics, series, plot
    islider sweep CONFIG.toml [--out P]          a sweep described in TOML (.zarr/.nc/.csv)
    islider chart P [--x d --y e --metric M]     charts of a sweep store
    islider verify STORE                         check a store's checksums, name the damage
    islider tolerance|sensitivity|optimize CONFIG.toml [--out STEM]  a design study
    islider animate [options] [--out F.gif|.mp4] the linkage moving, from one run
    islider explore [--port N] [--no-browser]    the interactive design explorer

User errors (bad values, bad TOML, missing files) print one line
``islider: error: ...`` on stderr and exit with status 2.

    parser.py    the argument parser (help texts from the vocabulary)
    settings.py  simulate's values: defaults, config, command line, with origins
    simulate.py  the simulate command
    commands.py  the reproduce, sweep and chart commands
    study_parsers.py  the design studies' subcommands on the parser
    study_config.py   a study's TOML: read, run, outputs and charts written
    study_examples.py the commented example config of each study
    studies.py   the tolerance, sensitivity and optimize commands
    animate.py   the animate command
    explore.py   the explore command (the app: islider_rs.explorer)
    verify.py    the verify command (the reader: islider_rs.store.reader)
    entry.py     main(): run a command, one-line errors
"""

from .entry import main
from .parser import PROG, CliError, build_parser

__all__ = ["PROG", "CliError", "build_parser", "main"]
