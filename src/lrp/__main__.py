"""``python -m lrp``: the same command line as the ``lrp`` script."""

from lrp.cli import entry

if __name__ == "__main__":
    entry()
