"""Helpers of the confirmatory scripts' tests: synthetic summary files in the driver's
format 1 (docs/data/confirmatory/README.md) and the plain statistics the known answers
are computed with, independently of the scripts under test."""
import math


def write(path, fields, tables):
    """A summary: format=1, the key=value fields, the tables {name: (columns, rows)}, end=1."""
    with open(path, "w") as f:
        f.write("format=1\n")
        for k, v in fields.items():
            f.write("%s=%s\n" % (k, v))
        for name, (cols, rows) in tables.items():
            f.write("table=%s rows=%d\n%s\n" % (name, len(rows), ",".join(cols)))
            for r in rows:
                f.write(",".join("%.17g" % v for v in r) + "\n")
        f.write("end=1\n")


def mean(v):
    return sum(v) / len(v)


def se(v):
    """Standard error of the mean: SD (n - 1) / sqrt n."""
    m = mean(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v))


def jackknife(values, stat):
    """Jackknife standard error of stat over leave-one-out sublists of values."""
    n = len(values)
    loo = [stat(values[:i] + values[i + 1:]) for i in range(n)]
    m = sum(loo) / n
    return math.sqrt((n - 1) / n * sum((v - m) ** 2 for v in loo))
