"""``python -m lrp``: the same command line as the ``lrp`` script."""

from lrp.cli import main

if __name__ == "__main__":
    main(prog_name="lrp")
