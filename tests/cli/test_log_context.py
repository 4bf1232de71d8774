"""Warnings name the input they are about (``treadsim.log_context.about``)."""

import logging

from treadsim.cli import main
from treadsim.log_context import about

LAT100 = "examples/data/bristle/lat100_{}_alpha.csv"


def test_records_inside_the_block_name_it_once_on_every_handler():
    log = logging.getLogger("treadsim.test_about")
    seen: list[list[str]] = [[], []]

    class Keep(logging.Handler):
        def __init__(self, out):
            super().__init__()
            self.out = out

        def emit(self, record):
            self.out.append(record.getMessage())

    handlers = [Keep(seen[0]), Keep(seen[1])]
    root = logging.getLogger()
    for h in handlers:
        root.addHandler(h)
    try:
        with about("B.csv"):
            log.warning("C at a bound (%s)", "x")
        log.warning("outside")
    finally:
        for h in handlers:
            root.removeHandler(h)
    assert seen == [["B.csv: C at a bound (x)", "outside"]] * 2


def test_names_with_percent_signs_and_nested_blocks():
    """'%' in a file name broke the record's formatting (the warning was lost); nested
    blocks read outermost first (review)."""
    log = logging.getLogger("treadsim.test_about")
    seen: list[str] = []

    class Keep(logging.Handler):
        def emit(self, record):
            seen.append(record.getMessage())

    handler = Keep()
    logging.getLogger().addHandler(handler)
    try:
        with about("run 3"), about("data/100%_B.csv"):
            log.warning("C at a bound (%s)", "C")
    finally:
        logging.getLogger().removeHandler(handler)
    assert seen == ["run 3: data/100%_B.csv: C at a bound (C)"]


def test_characterize_warnings_name_their_curve(caplog):
    """Three of the four shipped LAT100 curves give 'Magic Formula fit: C at a bound'
    (docs/analysis.md); each warning now names its file."""
    files = [LAT100.format(c) for c in "ABCE"]
    with caplog.at_level(logging.WARNING):
        assert main(["characterize", *files]) == 0
    warned = [r.getMessage() for r in caplog.records if "at a bound" in r.getMessage()]
    assert warned and all(w.split(" [alpha-sweep]: ")[0] in files for w in warned)
