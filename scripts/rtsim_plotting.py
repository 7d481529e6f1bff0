"""Shared pieces of rtsim's plot scripts (rtsim_precision_plot.py, rtsim_fidelity_plot.py):
errors in the scripts' format and exit statuses, reading the table a command wrote, and
loading matplotlib without a display."""
import csv
import sys


def fail(who, msg, status=2):
    """Print "WHO: error: MSG" and exit with `status` (2 bad input, 3 matplotlib missing)."""
    print(f"{who}: error: {msg}", file=sys.stderr)
    sys.exit(status)


def read_table(who, path, need, what):
    """The rows of CSV file `path` as dicts; exits naming the file if it is unreadable, has no
    rows (`what`: what a row is), or lacks a column of `need`."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(who, f"{path}: cannot read: {e.strerror}")
    if not rows:
        fail(who, f"{path}: no {what}")
    for col in need:
        if col not in rows[0]:
            fail(who, f"{path}: column '{col}' missing")
    return rows


def pyplot(who):
    """matplotlib.pyplot on the Agg backend; exits with status 3 if matplotlib is missing."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail(who, "matplotlib is not installed (python3-matplotlib)", 3)
    return plt
